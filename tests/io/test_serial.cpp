// The serial line formats, and the serial source on a real pseudo-terminal: a thread plays a
// firmware on the pty's master side while the source reads the slave (ptys go through termios,
// real ports through libserialport: serial_port.hpp).
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <thread>

#include "app/procedure/step_capture.hpp"
#include "core/base/random.hpp"
#include "core/model/plan.hpp"
#include "io/serial/line_format.hpp"
#include "io/sources/source.hpp"
#include "tests/support/capture_support.hpp"
#include "tests/support/pty_device.hpp"

namespace gyrocal {
namespace {

LineParser parser(const std::string& name, std::map<std::string, std::string> options = {}) {
  auto f = line_format(name, options, "test");
  EXPECT_TRUE(f.ok()) << f.error().message;
  return LineParser(*f);
}

TEST(LineFormat, MongooseLinesInBothSpellings) {
  LineParser p = parser("mongoose");
  for (const char* line : {"!ANG:,1.5,-2.0,90.1,SEN:,12,-3,250,-199,1,2,-30,-22,-2,99",
                           "!ANG:1.5,-2.0,90.1,SEN:12,-3,250,-199,1,2,-30,-22,-2"}) {
    auto r = p.parse(line);
    ASSERT_TRUE(r.ok()) << r.error().message;
    ASSERT_TRUE(r->has_value()) << line;
    const Sample& s = (*r)->sample;
    EXPECT_EQ(s.gyro_dps, Eigen::Vector3d(-199, 1, 2));
    EXPECT_EQ(s.accel_g, Eigen::Vector3d(12, -3, 250));
    EXPECT_EQ(s.mag, Eigen::Vector3d(-30, -22, -2));
    EXPECT_FALSE((*r)->has_time);
  }
  EXPECT_TRUE(p.channels().accel);
  EXPECT_TRUE(p.channels().mag);
  auto boot = p.parse("Mongoose v1.2 ready");
  ASSERT_TRUE(boot.ok());
  EXPECT_FALSE(boot->has_value());
  auto cut = p.parse("!ANG:,1.5,-2.0,90.1,SEN:,12,-3");
  ASSERT_FALSE(cut.ok());
  EXPECT_NE(cut.error().message.find("needs a value for 'az'"), std::string::npos)
      << cut.error().message;
}

TEST(LineFormat, CsvTakesAHeaderOrTheCount) {
  LineParser with_header = parser("csv");
  ASSERT_TRUE(with_header.parse("t,GX,gy,gz,temp").ok());
  auto r = with_header.parse("0.02,1,2,3,25.5");
  ASSERT_TRUE(r.ok() && r->has_value());
  EXPECT_EQ((*r)->sample.t_s, 0.02);
  EXPECT_EQ((*r)->sample.temp_c, 25.5);
  EXPECT_TRUE((*r)->has_time);
  EXPECT_TRUE(with_header.channels().temp);

  LineParser by_count = parser("csv");
  auto g = by_count.parse("1.5,-2,3e1");
  ASSERT_TRUE(g.ok() && g->has_value());
  EXPECT_EQ((*g)->sample.gyro_dps, Eigen::Vector3d(1.5, -2, 30));
  EXPECT_FALSE((*g)->has_time);
  LineParser five = parser("csv");
  auto bad = five.parse("1,2,3,4,5");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("send a header line"), std::string::npos);
  LineParser custom = parser("csv", {{"separator", "space"},
                                     {"fields", "t;-;gz;gy;gx"},
                                     {"prefix", "$G"},
                                     {"time_scale", "0.001"},
                                     {"gyro_scale", "0.01"}});
  auto c = custom.parse("$G 1500  7 300 200 100");
  ASSERT_TRUE(c.ok() && c->has_value()) << (c.ok() ? "" : c.error().message);
  EXPECT_DOUBLE_EQ((*c)->sample.t_s, 1.5);
  EXPECT_EQ((*c)->sample.gyro_dps, Eigen::Vector3d(1, 2, 3));
  auto unknown = line_format("nmea", {}, "source 'serial:/dev/x'");
  ASSERT_FALSE(unknown.ok());
  EXPECT_NE(unknown.error().message.find("mongoose, csv"), std::string::npos);
}

// Whatever a port delivers, a line parses or is refused with a reason: never a crash.
TEST(LineFormat, FuzzedLinesAreParsedOrRefused) {
  Random rng(14);
  const std::string alphabet = "0123456789.-+eE,:;! \tSENANG!abc\x7f\xc3";
  for (const char* name : {"mongoose", "csv"}) {
    LineParser p = parser(name);
    for (int trial = 0; trial < 5000; ++trial) {
      std::string line = trial % 2 ? "!ANG:" : "";
      const int n = static_cast<int>(rng.uniform() * 80);
      for (int i = 0; i < n; ++i)
        line += alphabet[static_cast<size_t>(rng.uniform() * static_cast<double>(alphabet.size()))];
      auto r = p.parse(line);
      if (!r) {
        EXPECT_FALSE(r.error().message.empty());
      } else if (*r) {
        EXPECT_TRUE((*r)->sample.gyro_dps.allFinite());
      }
    }
  }
}

using FakeFirmware = testing::PtyDevice;

std::string mongoose_line(int i) {
  return "!ANG:,0.1,0.2,0.3,SEN:,0,0,256," + std::to_string(-200 + i % 3) + ",1,2,30,0,-40\r\n";
}

TEST(SerialSource, ReadsAMongooseFirmwareOnAPty) {
  FakeFirmware firmware;
  firmware.play(mongoose_line, std::chrono::milliseconds(5), 100000);
  auto source = open_source("serial:" + firmware.path() + "@115200,format=mongoose");
  ASSERT_TRUE(source.ok()) << source.error().message;
  EXPECT_TRUE((*source)->traits().live);
  EXPECT_TRUE((*source)->channels().accel);
  EXPECT_TRUE((*source)->channels().mag);
  std::vector<Sample> buffer(64);
  int64_t got = 0;
  double last_t = -1;
  for (int reads = 0; reads < 200 && got < 100; ++reads) {
    auto r = (*source)->read(buffer, std::chrono::milliseconds(100));
    ASSERT_TRUE(r.ok()) << r.error().message;
    EXPECT_FALSE(r->step_ended);
    for (size_t i = 0; i < r->samples; ++i) {
      const Sample& s = buffer[i];
      EXPECT_GE(s.gyro_dps.x(), -200);
      EXPECT_LE(s.gyro_dps.x(), -198);
      EXPECT_EQ(s.accel_g.z(), 256);
      EXPECT_GT(s.t_s, last_t) << "host timestamps increase";
      last_t = s.t_s;
    }
    got += static_cast<int64_t>(r->samples);
  }
  EXPECT_GE(got, 100);
  const auto notes = (*source)->step_notes();
  ASSERT_FALSE(notes.empty());
  EXPECT_NE(notes[0].find("host's monotonic clock"), std::string::npos);
}

TEST(SerialSource, AStepIsCapturedForThePlansDurationWithTheDevicesTime) {
  FakeFirmware firmware;
  // 200 Hz of device time, sent in real time a little faster than that.
  firmware.play([](int i) { return std::to_string(i * 0.005) + ",0.5,-200.25,1\n"; },
                std::chrono::milliseconds(2), 100000);
  auto source = open_source("serial:" + firmware.path() + ",format=csv");
  ASSERT_TRUE(source.ok()) << source.error().message;
  Plan plan = default_plan();
  plan.steps.resize(1);
  plan.steps[0].duration_s = 0.5;
  auto capture = StepCapture::begin(plan, 0, **source, std::nullopt, "");
  ASSERT_TRUE(capture.ok()) << capture.error().message;
  auto record = capture_to_end(*capture, {});
  ASSERT_TRUE(record.ok()) << record.error().message;
  EXPECT_NEAR(static_cast<double>(capture->progress(false).samples), 100, 1);
  EXPECT_NEAR(record->capture.mean_dps.y(), -200.25, 1e-9);
  ASSERT_FALSE(record->source_notes.empty());
  EXPECT_EQ(record->source_notes[0], "timestamps: the device's t");
}

// Flushed at a step's start, the port is read from wherever the device was in its line: the
// rest of that line is dropped, even when it parses (cut inside its first field, "502.4400,…"
// reads as a sample at t = 4400, and the step would never reach its duration).
TEST(SerialSource, TheLineAStepsStartCutsIntoIsDropped) {
  FakeFirmware firmware;
  ASSERT_TRUE(firmware.write_all("0.5,-200.25,1\n501.00,0.5,-200.25,1\n501.02,0.5,-200.25,1\n"));
  auto source = open_source("serial:" + firmware.path() + ",format=csv");
  ASSERT_TRUE(source.ok()) << source.error().message;
  std::vector<Sample> buffer(64);
  auto warm = (*source)->read(buffer, std::chrono::milliseconds(500));
  ASSERT_TRUE(warm.ok()) << warm.error().message;
  ASSERT_GE(warm->samples, 1u);
  EXPECT_EQ(buffer[0].t_s, 501.0) << "the first line after opening is the rest of one";
  ASSERT_TRUE((*source)->begin_step(default_plan(), default_plan().steps[0]).ok());
  ASSERT_TRUE(firmware.write_all("4400,0.5,-200.25,1\n502.46,0.5,-200.25,1\n"));
  std::vector<double> t;
  for (int reads = 0; reads < 20 && t.empty(); ++reads) {
    auto r = (*source)->read(buffer, std::chrono::milliseconds(100));
    ASSERT_TRUE(r.ok()) << r.error().message;
    for (size_t i = 0; i < r->samples; ++i) t.push_back(buffer[i].t_s);
  }
  ASSERT_EQ(t.size(), 1u);
  EXPECT_EQ(t[0], 502.46);
}

TEST(SerialSource, AnUnpluggedDeviceIsAnErrorThatSaysSo) {
  FakeFirmware firmware;
  firmware.play(mongoose_line, std::chrono::milliseconds(5), 100000);
  auto source = open_source("serial:" + firmware.path() + ",format=mongoose");
  ASSERT_TRUE(source.ok()) << source.error().message;
  firmware.unplug();
  std::vector<Sample> buffer(64);
  Result<ReadResult> r = ReadResult{};
  for (int i = 0; i < 50 && r.ok(); ++i) r = (*source)->read(buffer, std::chrono::milliseconds(50));
  ASSERT_FALSE(r.ok());
  EXPECT_EQ(r.error().code, ErrorCode::kDevice);
  EXPECT_NE(r.error().message.find("unplugged"), std::string::npos) << r.error().message;
}

TEST(SerialSource, ASilentDeviceStallsTheCapture) {
  FakeFirmware firmware;
  firmware.play(mongoose_line, std::chrono::milliseconds(5), 40);  // then silence
  auto source = open_source("serial:" + firmware.path() + ",format=mongoose");
  ASSERT_TRUE(source.ok()) << source.error().message;
  auto record = testing::capture_step_to_end(**source, default_plan());
  ASSERT_FALSE(record.ok());
  EXPECT_NE(record.error().message.find("delivered nothing for 2.0 s"), std::string::npos)
      << record.error().message;
}

// A logger that sends in bursts says how long its silences may be (stall_s).
TEST(SerialSource, StallSSetsHowLongASilenceMayLast) {
  FakeFirmware firmware;
  firmware.play(mongoose_line, std::chrono::milliseconds(5), 40);  // then silence
  auto source = open_source("serial:" + firmware.path() + ",format=mongoose,stall_s=0.5");
  ASSERT_TRUE(source.ok()) << source.error().message;
  EXPECT_EQ((*source)->traits().stall_s, 0.5);
  auto record = testing::capture_step_to_end(**source, default_plan());
  ASSERT_FALSE(record.ok());
  EXPECT_NE(record.error().message.find("delivered nothing for 0.5 s"), std::string::npos)
      << record.error().message;
  auto zero = open_source("serial:" + firmware.path() + ",format=mongoose,stall_s=0");
  ASSERT_FALSE(zero.ok());
  EXPECT_NE(zero.error().message.find("stall_s must be positive"), std::string::npos)
      << zero.error().message;
}

TEST(SerialSource, WrongBaudOrFormatAndMissingPortsSayWhatToCheck) {
  FakeFirmware firmware;
  firmware.play([](int) { return std::string("\x13\x88\xfe garbage at the wrong baud\n"); },
                std::chrono::milliseconds(10), 1000);
  auto garbled = open_source("serial:" + firmware.path() + ",format=mongoose");
  ASSERT_FALSE(garbled.ok());
  EXPECT_NE(garbled.error().message.find("check the baud rate"), std::string::npos)
      << garbled.error().message;
  auto missing = open_source("serial:/dev/gyrocal-no-such-port");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("gyrocal devices"), std::string::npos)
      << missing.error().message;
  auto baud = open_source("serial:/dev/ttyS0@fast");
  ASSERT_FALSE(baud.ok());
  EXPECT_NE(baud.error().message.find("not a baud rate"), std::string::npos);
}

}  // namespace
}  // namespace gyrocal
