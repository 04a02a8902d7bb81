// The MCAP reader on files written record by record by its specification
// (tests/support/mcap_writer.hpp), and on real ROS 2 bags where they are at hand: the same
// samples as the ROS 1 bags they were recorded from.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "core/base/units.hpp"
#include "io/logs/log_file.hpp"
#include "io/logs/mcap.hpp"
#include "tests/support/mcap_writer.hpp"
#include "tests/support/test_support.hpp"

namespace gyrocal {
namespace {

using testing::McapWriter;

// An IMU at 50 Hz in three chunks (zstd, lz4, none), one in big-endian CDR, and a
// magnetometer; `finished`: with its data end, footer and closing magic.
std::string imu_mcap(bool finished) {
  McapWriter w;
  w.schema(1, "sensor_msgs/msg/Imu");
  w.schema(2, "sensor_msgs/msg/MagneticField");
  w.channel(3, 1, "/imu/data_raw");
  w.channel(4, 2, "/imu/mag");
  for (int i = 0; i < 9; ++i) {
    if (i == 3) w.end_chunk("zstd", true);
    if (i == 6) w.end_chunk("lz4");
    const double t = 10 + 0.02 * i;
    const double gyro[3] = {0.01 * i, -0.02, 0.5}, accel[3] = {0.1, 0.2, -9.80665};
    const auto ns = static_cast<uint64_t>((t + 0.005) * 1e9);
    w.message(3, ns, McapWriter::imu(i != 4, t, gyro, accel));
    const double field[3] = {20e-6, -5e-6, 40e-6};
    w.message(4, ns, McapWriter::magnetic_field(true, t, field));
  }
  w.end_chunk("");
  if (finished) w.finish();
  return w.bytes();
}

TEST(Mcap, ChannelsAndMessagesAcrossCompressedChunksInBothByteOrders) {
  testing::TempDir dir;
  for (bool finished : {true, false}) {
    const std::string path = dir / (finished ? "done.mcap" : "cut.mcap");
    testing::write_text(path, imu_mcap(finished) + (finished ? "" : std::string("\x05\x40", 2)));
    auto mcap = Mcap::read(path);
    ASSERT_TRUE(mcap.ok()) << mcap.error().message;
    ASSERT_EQ(mcap->channels().size(), 2u);
    EXPECT_EQ(mcap->channels()[0].type, "sensor_msgs/msg/Imu");
    EXPECT_EQ(mcap->channels()[0].count, 9u);
    EXPECT_EQ(mcap->notes().empty(), finished) << (mcap->notes().empty() ? "" : mcap->notes()[0]);

    auto imu = read_log_topic(path, "", LogGroup::kGyro);
    ASSERT_TRUE(imu.ok()) << imu.error().message;
    ASSERT_EQ(imu->samples.size(), 9u);
    for (int i = 0; i < 9; ++i) {
      const Sample& s = imu->samples[static_cast<size_t>(i)];
      EXPECT_NEAR(s.t_s, 10 + 0.02 * i, 1e-6);                       // the header's stamp
      EXPECT_NEAR(s.gyro_dps[0], 0.01 * i * kDegPerRad, 1e-9) << i;  // big-endian at 4 too
      EXPECT_NEAR(s.accel_g[2], -1.0, 1e-12);
    }
    auto mag = read_log_topic(path, "/imu/mag", LogGroup::kMag);
    ASSERT_TRUE(mag.ok());
    EXPECT_NEAR(mag->samples[8].mag[2], 40.0, 1e-9);
  }
  EXPECT_FALSE(Mcap::parse("#ROSBAG V2.0\n", "x.mcap").ok());
}

// A chunk whose records are not what its CRC says, or that does not decompress: an error that
// names the file and the chunk's byte.
TEST(Mcap, ADamagedChunkIsAnErrorNamingItsByte) {
  const double gyro[3] = {0, 0, 0}, accel[3] = {0, 0, 9.8};
  McapWriter wrong_crc;
  wrong_crc.schema(1, "sensor_msgs/msg/Imu");
  wrong_crc.channel(3, 1, "/imu");
  wrong_crc.message(3, 1, McapWriter::imu(true, 1, gyro, accel));
  wrong_crc.end_chunk("", false, 0xDEADBEEF);
  auto crc = Mcap::parse(wrong_crc.bytes(), "w.mcap");
  ASSERT_FALSE(crc.ok());
  EXPECT_NE(crc.error().message.find("w.mcap: the chunk at byte 42: its records' CRC is"),
            std::string::npos)
      << crc.error().message;
  McapWriter bad_zstd;
  bad_zstd.schema(1, "sensor_msgs/msg/Imu");
  bad_zstd.end_chunk("zstd");
  std::string bytes = bad_zstd.bytes();
  bytes[42 + 53] ^= 0x55;  // the zstd frame's magic, after the chunk's fields
  auto zstd = Mcap::parse(bytes, "z.mcap");
  ASSERT_FALSE(zstd.ok());
  EXPECT_NE(zstd.error().message.find("z.mcap: the chunk at byte 42: a zstd chunk does not "
                                      "decompress"),
            std::string::npos)
      << zstd.error().message;
}

// The real ROS 2 bags, written from the ROS 1 bags' messages unchanged: the same samples.
TEST(Mcap, RealRos2BagsGiveTheirRos1BagsSamples) {
  const std::filesystem::path data = GYROCAL_SHARED_DATA;
  if (!std::filesystem::exists(data / "ros2_imu_mag_phidgets_upside_down_imu_tools.mcap"))
    GTEST_SKIP() << "the real bags are not at " << data;
  struct Pair {
    const char *mcap, *bag, *topic;
    LogGroup group;
  };
  for (const Pair& p :
       {Pair{"ros2_imu_mag_phidgets_upside_down_imu_tools.mcap",
             "ros1_imu_mag_phidgets_upside_down_imu_tools.bag", "/imu/data_raw", LogGroup::kGyro},
        Pair{"ros2_imu_mag_phidgets_upside_down_imu_tools.mcap",
             "ros1_imu_mag_phidgets_upside_down_imu_tools.bag", "/imu/mag", LogGroup::kMag},
        Pair{"ros2_imu_husky_robot_localization_test1.mcap",
             "ros1_imu_husky_robot_localization_test1.bag", "/imu/data", LogGroup::kGyro}}) {
    auto two = read_log_topic(data / p.mcap, p.topic, p.group);
    auto one = read_log_topic(data / p.bag, p.topic, p.group);
    ASSERT_TRUE(two.ok()) << two.error().message;
    ASSERT_TRUE(one.ok()) << one.error().message;
    ASSERT_EQ(two->samples.size(), one->samples.size()) << p.mcap;
    for (size_t i = 0; i < one->samples.size(); ++i) {
      const Sample &a = one->samples[i], &b = two->samples[i];
      ASSERT_NEAR(a.t_s, b.t_s, 1e-9) << p.mcap << " " << i;
      for (const auto& [x, y] : {std::pair{a.gyro_dps, b.gyro_dps}, std::pair{a.accel_g, b.accel_g},
                                 std::pair{a.mag, b.mag}})
        for (int k = 0; k < 3; ++k)
          if (std::isnan(x[k]))
            ASSERT_TRUE(std::isnan(y[k])) << p.mcap << " " << i;
          else
            ASSERT_EQ(x[k], y[k]) << p.mcap << " " << i;
    }
  }
}

}  // namespace
}  // namespace gyrocal
