// The ROS 1 bag reader on bags written record by record by the format's description
// (tests/support/ros1_bag_writer.hpp), and on real robots' bags where they are at hand.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>

#include "core/base/units.hpp"
#include "io/logs/log_file.hpp"
#include "io/logs/ros1_bag.hpp"
#include "tests/support/ros1_bag_writer.hpp"
#include "tests/support/test_support.hpp"

namespace gyrocal {
namespace {

using testing::Ros1BagWriter;

// An IMU at 100 Hz and a magnetometer beside it, in three chunks (bz2, lz4, none), the second
// magnetometer reading NaN, a stamp left unset, and the recording cut off mid-record.
std::string imu_bag() {
  Ros1BagWriter w;
  w.connection(0, "/imu/data_raw", "sensor_msgs/Imu");
  w.connection(1, "/imu/mag", "sensor_msgs/MagneticField");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int i = 0; i < 10; ++i) {
    if (i == 3) w.end_chunk("bz2");
    if (i == 6) w.end_chunk("lz4");
    const double t = 100 + 0.01 * i;
    const double gyro[3] = {0.01 * i, -0.02, 0.5}, accel[3] = {0.1, 0.2, -9.80665};
    w.message(0, t + 0.003,
              Ros1BagWriter::imu(static_cast<uint32_t>(i), i == 7 ? 0 : t, gyro, accel));
    const double field[3] = {i == 1 ? nan : 20e-6, -5e-6, 40e-6};
    w.message(1, t + 0.004, Ros1BagWriter::magnetic_field(static_cast<uint32_t>(i), t, field));
  }
  w.end_chunk("none");
  return w.bytes() + Ros1BagWriter::le(40, 4) + "cut";
}

TEST(Ros1Bag, ConnectionsAndMessagesAcrossCompressedChunksAndACutEnd) {
  auto bag = Ros1Bag::parse(imu_bag(), "t.bag");
  ASSERT_TRUE(bag.ok()) << bag.error().message;
  ASSERT_EQ(bag->connections().size(), 2u);
  EXPECT_EQ(bag->connections()[0].topic, "/imu/data_raw");
  EXPECT_EQ(bag->connections()[0].type, "sensor_msgs/Imu");
  EXPECT_EQ(bag->connections()[0].count, 10u);
  EXPECT_EQ(bag->connections()[1].count, 10u);
  ASSERT_EQ(bag->notes().size(), 1u);
  EXPECT_NE(bag->notes()[0].find("ends mid-record at byte " + std::to_string(imu_bag().size() - 7) +
                                 " (a recording cut off)"),
            std::string::npos)
      << bag->notes()[0];
  EXPECT_FALSE(Ros1Bag::parse("#ROSBAG V1.2\n", "old.bag").ok());
}

// A bz2 chunk that does not decompress: an error naming the file and the chunk's byte.
TEST(Ros1Bag, ADamagedChunkIsAnErrorNamingItsByte) {
  Ros1BagWriter w;
  w.connection(0, "/imu", "sensor_msgs/Imu");
  const double g[3] = {0, 0, 0}, a[3] = {0, 0, 9.8};
  for (int i = 0; i < 20; ++i) w.message(0, 1 + i, Ros1BagWriter::imu(0, 1 + i, g, a));
  w.end_chunk("bz2");
  std::string bytes = w.bytes();
  bytes[bytes.size() - 20] ^= 0x55;
  auto bag = Ros1Bag::parse(bytes, "d.bag");
  ASSERT_FALSE(bag.ok());
  EXPECT_NE(bag.error().message.find("d.bag: the chunk at byte 13: a bz2 chunk does not "
                                     "decompress"),
            std::string::npos)
      << bag.error().message;
}

TEST(Ros1Bag, ImuAndMagneticFieldBecomeSamplesAtTheirHeaderStamps) {
  testing::TempDir dir;
  const std::string path = dir / "imu.bag";
  testing::write_text(path, imu_bag());
  ASSERT_TRUE(is_log_file(path));
  auto imu = read_log_topic(path, "", LogGroup::kGyro);
  ASSERT_TRUE(imu.ok()) << imu.error().message;
  EXPECT_EQ(imu->topic, "/imu/data_raw");
  ASSERT_EQ(imu->samples.size(), 10u);
  EXPECT_NEAR(imu->samples[3].t_s, 100.03, 1e-6);   // the header's stamp, not the bag's time
  EXPECT_NEAR(imu->samples[7].t_s, 100.073, 1e-6);  // no stamp: the bag's time
  EXPECT_NEAR(imu->samples[3].gyro_dps[0], 0.03 * kDegPerRad, 1e-9);
  EXPECT_NEAR(imu->samples[3].accel_g[2], -1.0, 1e-12);
  EXPECT_TRUE(std::isnan(imu->samples[3].mag[0]));
  auto mag = read_log_topic(path, "", LogGroup::kMag);
  ASSERT_TRUE(mag.ok()) << mag.error().message;
  EXPECT_NEAR(mag->samples[0].mag[2], 40.0, 1e-9);  // tesla to µT
  EXPECT_TRUE(std::isnan(mag->samples[1].mag[0]));
  std::string notes;
  for (const auto& n : mag->notes) notes += n + "\n";
  EXPECT_NE(notes.find("1 of /imu/mag's messages miss a reading (NaN)"), std::string::npos)
      << notes;
  auto listing = list_log(path);
  ASSERT_TRUE(listing.ok());
  EXPECT_EQ(listing->kind, "ROS 1 bag");
  EXPECT_NEAR(listing->topics[0].rate_hz, 100, 1e-6);
}

// Real robots' bags (their counts as the fixtures' sources give them), where they are at hand.
TEST(Ros1Bag, RealBagsOfFiveRobots) {
  const std::filesystem::path data = GYROCAL_SHARED_DATA;
  if (!std::filesystem::exists(data / "ros1_imu_mag_phidgets_upside_down_imu_tools.bag"))
    GTEST_SKIP() << "the real bags are not at " << data;
  struct Expected {
    const char* file;
    const char* topic;
    size_t count;
  };
  for (const Expected& e :
       {Expected{"ros1_imu_husky_robot_localization_test1.bag", "/imu/data", 11865},
        Expected{"ros1_imu_jackal_robot_localization_test2.bag", "/imu/data", 3061},
        Expected{"ros1_imu_mag_ardrone_imu_tools.bag", "/ardrone/mag", 4308},
        Expected{"ros1_imu_mag_phidgets_upside_down_imu_tools.bag", "/imu/data_raw", 13964},
        Expected{"ros1_imu_mag_sparkfun_razor_imu_tools.bag", "/imu/mag", 2144}}) {
    const std::string path = data / e.file;
    auto record = read_log_topic(path, e.topic, LogGroup::kGyro);
    ASSERT_TRUE(record.ok()) << record.error().message;
    EXPECT_EQ(record->samples.size(), e.count) << e.file;
  }
  // The Phidgets board lies upside down: gravity along −z; half its magnetometer's messages
  // are NaN (no new reading), the rest 34–53 µT.
  const std::string phidgets = data / "ros1_imu_mag_phidgets_upside_down_imu_tools.bag";
  auto imu = read_log_topic(phidgets, "/imu/data_raw", LogGroup::kGyro);
  ASSERT_TRUE(imu.ok());
  EXPECT_NEAR(imu->samples.front().accel_g[2], -1.006, 0.02);
  auto mag = read_log_topic(phidgets, "/imu/mag", LogGroup::kMag);
  ASSERT_TRUE(mag.ok());
  size_t missing = 0;
  for (const Sample& s : mag->samples) {
    if (!has_reading(s.mag)) {
      ++missing;
      continue;
    }
    EXPECT_GT(s.mag.norm(), 30);
    EXPECT_LT(s.mag.norm(), 56);
  }
  EXPECT_EQ(missing, 6990u);
}

}  // namespace
}  // namespace gyrocal
