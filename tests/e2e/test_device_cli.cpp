// The device commands through the real binary: hid describe and decode on descriptor files,
// record and capture, and `run --auto` on a serial device played on a real pty by the
// simulator, whose truth the fit must recover.
#include <gtest/gtest.h>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "core/model/model.hpp"
#include "io/formats/plan_file.hpp"
#include "io/sources/sim_source.hpp"
#include "tests/support/cli_support.hpp"
#include "tests/support/fit_bench.hpp"
#include "tests/support/fit_json.hpp"
#include "tests/support/hid_descriptors.hpp"
#include "tests/support/pty_device.hpp"
#include "tests/support/test_support.hpp"

namespace gyrocal {
namespace {

using nlohmann::json;
using testing::TempDir;

using testing::gyrocal;

std::string hex_lines(const std::vector<uint8_t>& bytes) {
  std::string out;
  for (size_t i = 0; i < bytes.size(); ++i)
    out += fmt::format("{:02x}{}", bytes[i], i % 16 == 15 ? "\n" : " ");
  return out + "\n";
}

using testing::expect_truth_within_4_sigma;

TEST(DeviceCli, HidDescribeNamesTheFieldsAndDecodeWritesReplayCsv) {
  TempDir dir;
  testing::write_text(dir / "gyro.hex",
                      "# a gyrometer\n" + hex_lines(testing::gyrometer_descriptor()));
  const auto bytes = testing::gyrometer_descriptor();
  testing::write_text(dir / "gyro.bin", std::string(bytes.begin(), bytes.end()));
  for (const char* file : {"gyro.hex", "gyro.bin"}) {
    const auto d = gyrocal("hid describe " + dir / file);
    ASSERT_EQ(d.exit_code, 0) << d.err;
    EXPECT_NE(d.out.find("gx   report 1 bits 16..31 signed ×0.01"), std::string::npos) << d.out;
    EXPECT_NE(d.out.find("full scale ±327.67 °/s"), std::string::npos) << d.out;
  }
  testing::write_text(dir / "reports.txt", "01 02 00 20 4e 9c ff 01 00\n010200204e9cff0100\n");
  const auto decoded = gyrocal("hid decode " + dir / "gyro.hex" + " " + dir / "reports.txt");
  ASSERT_EQ(decoded.exit_code, 0) << decoded.err;
  EXPECT_NE(decoded.out.find("t,gx,gy,gz\n0,200,-1,0.01\n0.01,200,-1,0.01\n"), std::string::npos)
      << decoded.out;
  testing::write_text(dir / "bad.txt", "01 02 00 20 4e 9c ff 01 00\n01 02 00\n");
  const auto bad = gyrocal("hid decode " + dir / "gyro.hex" + " " + dir / "bad.txt");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("bad.txt line 2: report id 1: 2 data bytes, the layout needs 8"),
            std::string::npos)
      << bad.err;
  testing::write_text(dir / "mouse.hex",
                      "05 01 09 02 a1 01 09 30 15 81 25 7f 75 08 95 01 81 02 c0\n");
  const auto mouse = gyrocal("hid describe " + dir / "mouse.hex");
  EXPECT_EQ(mouse.exit_code, 2);
  EXPECT_NE(mouse.err.find("vendor layout file"), std::string::npos) << mouse.err;
}

TEST(DeviceCli, RecordedStepsReplayIntoTheSameFit) {
  TempDir dir;
  for (const Step& step : default_plan().steps) {
    const auto r = gyrocal("record --source sim,seed=5 --step " + step.id + " -o " +
                           dir / ("rec/" + step.id + ".csv"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  const auto replayed =
      gyrocal("run --source replay:" + dir / "rec" + " --session " + dir / "s" + " --json");
  const auto direct = gyrocal("run --source sim,seed=5 --session " + dir / "d" + " --json");
  ASSERT_EQ(direct.exit_code, 0) << direct.err;
  ASSERT_EQ(replayed.exit_code, direct.exit_code) << replayed.err;
  const json a = json::parse(replayed.out), b = json::parse(direct.out);
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(a["gain"][i].get<double>(), b["gain"][i].get<double>(), 1e-6);
  // The recorded files carry the accelerometer's static windows and the magnetometer's
  // circles: both sensors are calibrated from the replay as from the simulator.
  for (const char* sensor : {"accelerometer", "magnetometer"}) {
    SCOPED_TRACE(sensor);
    ASSERT_FALSE(a[sensor].is_null()) << a[std::string(sensor) + "_note"];
    ASSERT_FALSE(b[sensor].is_null());
    EXPECT_EQ(a[sensor]["verdict"]["trustworthy"], b[sensor]["verdict"]["trustworthy"]);
  }
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(a["accelerometer"]["gain"][i].get<double>(),
                b["accelerometer"]["gain"][i].get<double>(), 1e-6);
    EXPECT_NEAR(a["accelerometer"]["bias_g"][i].get<double>(),
                b["accelerometer"]["bias_g"][i].get<double>(), 1e-6);
    EXPECT_NEAR(a["magnetometer"]["hard_iron"][i].get<double>(),
                b["magnetometer"]["hard_iron"][i].get<double>(), 1e-4);
  }
}

TEST(DeviceCli, CaptureTakesOneStepAtATime) {
  TempDir dir;
  const std::string session = dir / "s";
  for (const Step& step : default_plan().steps) {
    const auto r = gyrocal("capture --session " + session + " --step " + step.id + " --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(json::parse(r.out)["status"], "done");
  }
  const auto fit = gyrocal("fit --session " + session + " --json");
  ASSERT_EQ(fit.exit_code, 0) << fit.err;
  expect_truth_within_4_sigma(json::parse(fit.out), "captured step by step");
  const auto unknown = gyrocal("capture --session " + session + " --step z-0");
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.err.find("its steps: x-z-0"), std::string::npos);
}

// A serial IMU on a pty, played by the simulator (play_live_bench): the run starts each step on
// its own when it sees the cube placed and the platter settled.
TEST(DeviceCli, RunOnASerialDeviceStartsEachStepWhenTheCubeIsPlaced) {
  TempDir dir;
  testing::PtyDevice device;
  testing::play_live_bench(device, dir / "plan.toml");
  const auto r = gyrocal(fmt::format(
      "run --source serial:{},format=csv,stall_s=20 --plan {} --session {} --auto --json",
      device.path(), dir / "plan.toml", dir / "s"));
  device.stop();
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("the step starts when the pose and the rate are right"), std::string::npos);
  EXPECT_NE(r.err.find("waiting for "), std::string::npos) << r.err;
  const json fit = json::parse(r.out);
  EXPECT_EQ(fit["steps"].size(), default_plan().steps.size());
  expect_truth_within_4_sigma(fit, "serial device");
}

}  // namespace
}  // namespace gyrocal
