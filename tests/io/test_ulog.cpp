// The ULog reader on logs written byte by byte by its specification (tests/support/
// ulog_writer.hpp), with their edge cases, and on real PX4 logs where they are at hand.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>

#include "core/base/units.hpp"
#include "io/logs/log_file.hpp"
#include "io/logs/ulog.hpp"
#include "io/logs/ulog_imu.hpp"
#include "tests/support/test_support.hpp"
#include "tests/support/ulog_writer.hpp"

namespace gyrocal {
namespace {

using testing::ULogWriter;

const char* kSensorCombined =
    "sensor_combined:uint64_t timestamp;float[3] gyro_rad;uint32_t gyro_integral_dt;"
    "int32_t accelerometer_timestamp_relative;float[3] accelerometer_m_s2;"
    "uint32_t accelerometer_integral_dt;uint8_t accelerometer_clipping;uint8_t[3] _padding0;";
const char* kSensorGyro =
    "sensor_gyro:uint64_t timestamp;uint64_t timestamp_sample;uint32_t device_id;float x;"
    "float y;float z;float temperature;uint32_t error_count;uint8_t[3] clip_counter;"
    "uint8_t[5] _padding0;";
const char* kVehicleMagnetometer =
    "vehicle_magnetometer:uint64_t timestamp;float[3] magnetometer_ga;uint8_t[4] _padding0;";

// A sensor_combined payload without its trailing padding, as PX4 logs it.
std::string combined(uint64_t t_us, float gx, float ax) {
  return ULogWriter::le(t_us, 8) + ULogWriter::f32(gx) + ULogWriter::f32(0) + ULogWriter::f32(0) +
         ULogWriter::le(4000, 4) + ULogWriter::le(0, 4) + ULogWriter::f32(ax) + ULogWriter::f32(0) +
         ULogWriter::f32(-9.80665F) + ULogWriter::le(4000, 4) + ULogWriter::le(0, 1);
}

std::string gyro(uint64_t t_us, uint64_t sample_us, float x, float temp) {
  return ULogWriter::le(t_us, 8) + ULogWriter::le(sample_us, 8) + ULogWriter::le(7, 4) +
         ULogWriter::f32(x) + ULogWriter::f32(0.5F) + ULogWriter::f32(-0.25F) +
         ULogWriter::f32(temp) + ULogWriter::le(0, 4) + std::string(3, '\0');
}

TEST(ULog, FormatsAreFlattenedWithTheirOffsetsAndATrailingPaddingIsLeftOutOfData) {
  ULogWriter w;
  w.format("vec:float x;float y;float z;");
  w.format("imu:uint64_t timestamp;float[3] gyro_rad;vec acc;vec[2] pair;uint8_t[3] _padding0;");
  w.add(0, 0, "imu");
  const std::string full(59, '\x01'), short_of_padding(56, '\x02'), too_short(55, '\x03');
  w.data(0, full).data(0, short_of_padding).data(0, too_short);
  auto log = ULog::parse(w.bytes(), "t.ulg");
  ASSERT_TRUE(log.ok()) << log.error().message;
  ASSERT_EQ(log->topics().size(), 1u);
  const ULogFormat& f = log->format_of(log->topics()[0]);
  EXPECT_EQ(f.size, 59u);
  EXPECT_EQ(f.data_size, 56u);
  ASSERT_TRUE(f.field("gyro_rad"));
  EXPECT_EQ(f.field("gyro_rad")->offset, 8u);
  EXPECT_EQ(f.field("gyro_rad")->count, 3u);
  EXPECT_EQ(f.field("acc.y")->offset, 24u);
  EXPECT_EQ(f.field("pair[1].z")->offset, 52u);
  EXPECT_FALSE(f.field("_padding0"));
  EXPECT_EQ(log->topics()[0].messages.size(), 2u);
  ASSERT_EQ(log->notes().size(), 1u);
  EXPECT_NE(log->notes()[0].find("1 data messages skipped"), std::string::npos);
}

TEST(ULog, ImuTopicsBecomeSamplesInGyrocalsUnitsAtTheirSampleTimes) {
  testing::TempDir dir;
  ULogWriter w;
  w.format(kSensorCombined).format(kSensorGyro).format(kVehicleMagnetometer);
  w.add(0, 0, "sensor_combined").add(0, 1, "sensor_gyro").add(1, 2, "sensor_gyro");
  w.add(0, 3, "vehicle_magnetometer");
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int i = 0; i < 5; ++i) {
    const uint64_t t = 2000000 + 5000 * static_cast<uint64_t>(i);
    w.data(0, combined(t, 0.1F * static_cast<float>(i), 4.903325F));
    w.data(2, gyro(t + 100, t, 1.0F, 41.5F));
    const float m = i == 2 ? nan : 0.45F;
    w.data(3, ULogWriter::le(t, 8) + ULogWriter::f32(m) + ULogWriter::f32(0) + ULogWriter::f32(0));
  }
  w.data(1, gyro(2000000, 2000000, 2.0F, 40));
  const std::string path = dir / "imu.ulg";
  testing::write_text(path, w.bytes());
  ASSERT_TRUE(is_log_file(path));

  auto several = read_log_topic(path, "", LogGroup::kGyro);
  ASSERT_FALSE(several.ok());
  EXPECT_NE(several.error().message.find(
                "several topics carry the gyro's readings: sensor_combined (5 messages), "
                "sensor_gyro (1 messages), sensor_gyro:1 (5 messages)"),
            std::string::npos)
      << several.error().message;

  auto second = read_log_topic(path, "sensor_gyro:1", LogGroup::kGyro);
  ASSERT_TRUE(second.ok()) << second.error().message;
  ASSERT_EQ(second->samples.size(), 5u);
  EXPECT_DOUBLE_EQ(second->samples[1].t_s, 2.005);  // timestamp_sample, not timestamp
  EXPECT_NEAR(second->samples[1].gyro_dps[0], kDegPerRad, 1e-5);
  EXPECT_NEAR(second->samples[1].gyro_dps[2], -0.25 * kDegPerRad, 1e-5);
  EXPECT_NEAR(second->samples[1].temp_c, 41.5, 1e-6);
  EXPECT_TRUE(std::isnan(second->samples[1].accel_g[0]));
  EXPECT_FALSE(second->content.accel);

  auto both = read_log_topic(path, "sensor_combined", LogGroup::kAccel);
  ASSERT_TRUE(both.ok());
  EXPECT_TRUE(both->content.gyro && both->content.accel && !both->content.mag);
  EXPECT_NEAR(both->samples[3].gyro_dps[0], 0.3 * kDegPerRad, 1e-5);
  EXPECT_NEAR(both->samples[3].accel_g[0], 0.5, 1e-6);
  EXPECT_NEAR(both->samples[3].accel_g[2], -1.0, 1e-6);

  auto mag = read_log_topic(path, "", LogGroup::kMag);
  ASSERT_TRUE(mag.ok()) << mag.error().message;
  EXPECT_EQ(mag->topic, "vehicle_magnetometer");
  EXPECT_NEAR(mag->samples[0].mag[0], 45.0, 1e-5);  // gauss to µT
  EXPECT_TRUE(std::isnan(mag->samples[2].mag[0]));  // a NaN is a missing reading
  ASSERT_FALSE(mag->notes.empty());
  EXPECT_NE(mag->notes.back().find("1 of vehicle_magnetometer's messages miss a reading"),
            std::string::npos);

  auto none = read_log_topic(path, "sensor_accel", LogGroup::kAccel);
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.error().message.find("no topic sensor_accel; its IMU topics: sensor_combined, "
                                      "sensor_gyro, sensor_gyro:1, vehicle_magnetometer"),
            std::string::npos)
      << none.error().message;

  auto listing = list_log(path);
  ASSERT_TRUE(listing.ok());
  EXPECT_EQ(listing->kind, "ULog v1");
  ASSERT_EQ(listing->topics.size(), 4u);
  EXPECT_EQ(listing->topics[2].label, "sensor_gyro:1");
  EXPECT_NEAR(listing->topics[0].rate_hz, 200, 1e-9);
}

// Dropouts, a damaged stretch (resumed at the next sync message) and a cut-off end: each
// counted in a note, every whole message around them kept.
TEST(ULog, DropoutsADamagedStretchAndACutOffEndAreNotedAndTheRestIsRead) {
  ULogWriter w;
  w.format(kSensorCombined).add(0, 0, "sensor_combined");
  w.data(0, combined(1000, 0, 0)).dropout(25);
  w.raw(std::string(7, '\0')).raw("garbage").sync();
  w.data(0, combined(2000, 0, 0)).data(0, combined(3000, 0, 0));
  w.raw(ULogWriter::le(47, 2) + "D" + ULogWriter::le(0, 2) + "cut");
  auto log = ULog::parse(w.bytes(), "t.ulg");
  ASSERT_TRUE(log.ok()) << log.error().message;
  EXPECT_EQ(log->topics()[0].messages.size(), 3u);
  std::string notes;
  for (const auto& n : log->notes()) notes += n + "\n";
  EXPECT_NE(notes.find("1 dropouts: the logger lost 25 ms"), std::string::npos) << notes;
  EXPECT_NE(notes.find("1 damaged stretches"), std::string::npos) << notes;
  EXPECT_NE(notes.find("the last message is cut off at byte " + std::to_string(w.size() - 8)),
            std::string::npos)
      << notes;
}

// Data appended to a log whose last message was cut where the appending began: the reader goes
// on at the appended offset, as the flag bits give it.
TEST(ULog, AppendedDataIsReadFromItsOffsetPastACutMessage) {
  ULogWriter w;
  w.format(kSensorCombined).add(0, 0, "sensor_combined");
  w.data(0, combined(1000, 0, 0));
  w.raw(ULogWriter::le(47, 2) + "D" + ULogWriter::le(0, 2) + std::string(10, 'x'));
  w.append_here(0);
  w.data(0, combined(2000, 0, 0)).data(0, combined(3000, 0, 0));
  auto log = ULog::parse(w.bytes(), "t.ulg");
  ASSERT_TRUE(log.ok()) << log.error().message;
  const ULogTopic& topic = log->topics()[0];
  ASSERT_EQ(topic.messages.size(), 3u);
  const ULogFormat& f = log->format_of(topic);
  EXPECT_EQ(ULog::number(log->payload(topic.messages[1], f), *f.field("timestamp")), 2000);
}

TEST(ULog, WhatIsNotAULogOrSetsAnUnknownFlagIsRefusedVersionZeroIsRead) {
  EXPECT_FALSE(ULog::parse("t,gx,gy,gz\n0,1,2,3\n", "a.csv").ok());
  EXPECT_FALSE(ULog::parse("ULog", "short.ulg").ok());
  const auto refused = ULog::parse(ULogWriter(1, 0x02).bytes(), "new.ulg");
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message.find("incompatible flags"), std::string::npos);
  auto bad = ULog::parse(ULogWriter().format("no colon here").bytes(), "f.ulg");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("f.ulg: a format without its name"), std::string::npos);
  ULogWriter v0(0);
  v0.format(kSensorCombined).add(0, 0, "sensor_combined").data(0, combined(5, 0, 0));
  auto log = ULog::parse(v0.bytes(), "v0.ulg");
  ASSERT_TRUE(log.ok()) << log.error().message;
  EXPECT_EQ(log->version(), 0);
  EXPECT_EQ(log->topics()[0].messages.size(), 1u);
}

// A format that names itself, or a type no format defines: the topic is left out with a note,
// the rest of the log is read.
TEST(ULog, ATopicWhoseFormatDoesNotResolveIsLeftOutWithANote) {
  ULogWriter w;
  w.format("loop:uint64_t timestamp;loop inner;").format("odd:uint64_t timestamp;nothing x;");
  w.format(kSensorCombined);
  w.add(0, 0, "loop").add(0, 1, "odd").add(0, 2, "sensor_combined");
  w.data(2, combined(1, 0, 0));
  auto log = ULog::parse(w.bytes(), "t.ulg");
  ASSERT_TRUE(log.ok()) << log.error().message;
  ASSERT_EQ(log->topics().size(), 1u);
  EXPECT_EQ(log->topics()[0].name, "sensor_combined");
  EXPECT_EQ(log->notes().size(), 2u);
}

// Real PX4 logs (their counts as the fixtures' sources give them), where they are at hand.
TEST(ULog, RealLogsFromFourFlightControllers) {
  const std::filesystem::path data = GYROCAL_SHARED_DATA;
  if (!std::filesystem::exists(data / "px4_ulog_v0_auavx21_pyulog_sample.ulg"))
    GTEST_SKIP() << "the real logs are not at " << data;
  struct Expected {
    const char* file;
    int version;
    const char* topic;
    size_t count;
  };
  for (const Expected& e :
       {Expected{"px4_ulog_v0_auavx21_pyulog_sample.ulg", 0, "sensor_combined", 17070},
        Expected{"px4_ulog_cubeorange_pyulog_sample_log_small.ulg", 1, "sensor_combined", 1298},
        Expected{"px4_ulog_cubeorange_pyulog_sample_log_small.ulg", 1, "vehicle_magnetometer", 319},
        Expected{"px4_ulog_cubeorange_pyulog_sample_log_small.ulg", 1, "sensor_gyro:2", 6},
        Expected{"px4_ulog_appended_fmuv4pro_pyulog_sample_appended_multiple.ulg", 1,
                 "sensor_combined", 2373},
        Expected{"px4_ulog_fmuv6c_foxglove_mcap_test_ulog.ulg", 1, "sensor_combined", 1297}}) {
    const std::string path = data / e.file;
    auto log = ULog::read(path);
    ASSERT_TRUE(log.ok()) << log.error().message;
    EXPECT_EQ(log->version(), e.version) << e.file;
    const ULogTopic* topic = log->topic(e.topic);
    ASSERT_TRUE(topic) << e.file << " " << e.topic;
    EXPECT_EQ(topic->messages.size(), e.count) << e.file << " " << e.topic;
    auto record = read_log_topic(path, e.topic, LogGroup::kGyro);
    ASSERT_TRUE(record.ok()) << record.error().message;
    for (const Sample& s : record->samples) {
      if (record->content.accel && has_reading(s.accel_g)) {
        EXPECT_LT(s.accel_g.norm(), 8.0) << e.file;  // in g, not m/s²
      }
      if (record->content.mag && has_reading(s.mag)) {
        EXPECT_TRUE(s.mag.norm() > 10 && s.mag.norm() < 200) << e.file << ": µT";
      }
    }
  }
}

}  // namespace
}  // namespace gyrocal
