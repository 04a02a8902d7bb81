// rosbag2's sqlite3 storage: bags written with rosbag2's tables through libsqlite3 (a split bag
// of two files, a compressed one, an SQLite file that is no bag), and the real ROS 2 bag where
// it is at hand: the samples of the ROS 1 bag it was made from.
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <filesystem>

#include "core/base/units.hpp"
#include "io/logs/log_file.hpp"
#include "io/logs/rosbag2_sqlite.hpp"
#include "tests/support/mcap_writer.hpp"
#include "tests/support/test_support.hpp"

namespace gyrocal {
namespace {

using testing::McapWriter;

// A .db3 as `ros2 bag record` writes it (schema version 3), with the IMU's messages from
// `first` on, 50 Hz, in CDR.
void write_db3(const std::string& path, int first, int count) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  const char* schema =
      "CREATE TABLE schema(schema_version INTEGER PRIMARY KEY,ros_distro TEXT NOT NULL);"
      "CREATE TABLE topics(id INTEGER PRIMARY KEY,name TEXT NOT NULL,type TEXT NOT NULL,"
      "serialization_format TEXT NOT NULL,offered_qos_profiles TEXT NOT NULL);"
      "CREATE TABLE messages(id INTEGER PRIMARY KEY,topic_id INTEGER NOT NULL,"
      "timestamp INTEGER NOT NULL,data BLOB NOT NULL);"
      "INSERT INTO topics VALUES(1,'/imu/data','sensor_msgs/msg/Imu','cdr','');"
      "INSERT INTO topics VALUES(2,'/odom','nav_msgs/msg/Odometry','cdr','');";
  ASSERT_EQ(sqlite3_exec(db, schema, nullptr, nullptr, nullptr), SQLITE_OK);
  sqlite3_stmt* insert = nullptr;
  sqlite3_prepare_v2(db, "INSERT INTO messages(topic_id,timestamp,data) VALUES(1,?1,?2)", -1,
                     &insert, nullptr);
  for (int i = first; i < first + count; ++i) {
    const double t = 5 + 0.02 * i;
    const double gyro[3] = {0.001 * i, 0, 0}, accel[3] = {0, 0, 9.80665};
    const std::string m = McapWriter::imu(true, t, gyro, accel);
    sqlite3_bind_int64(insert, 1, static_cast<sqlite3_int64>((t + 0.001) * 1e9));
    sqlite3_bind_blob(insert, 2, m.data(), static_cast<int>(m.size()), SQLITE_TRANSIENT);
    ASSERT_EQ(sqlite3_step(insert), SQLITE_DONE);
    sqlite3_reset(insert);
  }
  sqlite3_finalize(insert);
  sqlite3_close(db);
}

TEST(Rosbag2Sqlite, ASplitBagIsReadFileByFileInItsNumbersOrder) {
  testing::TempDir dir;
  std::filesystem::create_directories(dir / "bag");
  write_db3(dir / "bag/bag_10.db3", 20, 10);  // after bag_2 by its number, not its name
  write_db3(dir / "bag/bag_2.db3", 10, 10);
  write_db3(dir / "bag/bag_0.db3", 0, 10);
  testing::write_text(dir / "bag/metadata.yaml",
                      "rosbag2_bagfile_information:\n  compression_format: \"\"\n");
  ASSERT_TRUE(is_log_file(dir / "bag"));
  auto listing = list_log(dir / "bag");
  ASSERT_TRUE(listing.ok()) << listing.error().message;
  EXPECT_EQ(listing->kind, "ROS 2 bag (sqlite3)");
  ASSERT_EQ(listing->topics.size(), 2u);
  EXPECT_EQ(listing->topics[0].count, 30u);
  EXPECT_NEAR(listing->topics[0].rate_hz, 50, 1e-6);
  EXPECT_FALSE(listing->topics[1].content.any());  // odometry: listed, not read
  auto imu = read_log_topic(dir / "bag", "", LogGroup::kGyro);
  ASSERT_TRUE(imu.ok()) << imu.error().message;
  ASSERT_EQ(imu->samples.size(), 30u);
  for (int i = 0; i < 30; ++i) {
    EXPECT_NEAR(imu->samples[static_cast<size_t>(i)].t_s, 5 + 0.02 * i, 1e-6) << i;
    EXPECT_NEAR(imu->samples[static_cast<size_t>(i)].gyro_dps[0], 0.001 * i * kDegPerRad, 1e-9);
  }
  // One file of it alone is a bag too.
  auto one = read_log_topic(dir / "bag/bag_2.db3", "/imu/data", LogGroup::kGyro);
  ASSERT_TRUE(one.ok()) << one.error().message;
  EXPECT_EQ(one->samples.size(), 10u);
}

TEST(Rosbag2Sqlite, ACompressedBagAndAnSqliteFileThatIsNoBagAreRefusedByName) {
  testing::TempDir dir;
  std::filesystem::create_directories(dir / "zstd");
  write_db3(dir / "zstd/b_0.db3", 0, 3);
  testing::write_text(dir / "zstd/metadata.yaml",
                      "rosbag2_bagfile_information:\n  compression_format: zstd\n");
  auto compressed = list_log(dir / "zstd");
  ASSERT_FALSE(compressed.ok());
  EXPECT_NE(compressed.error().message.find("ros2 bag decompress"), std::string::npos);

  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open((dir / "other.db3").c_str(), &db), SQLITE_OK);
  sqlite3_exec(db, "CREATE TABLE t(x);", nullptr, nullptr, nullptr);
  sqlite3_close(db);
  auto other = list_log(dir / "other.db3");
  ASSERT_FALSE(other.ok());
  EXPECT_NE(other.error().message.find("other.db3: not a rosbag2 bag"), std::string::npos)
      << other.error().message;
}

TEST(Rosbag2Sqlite, TheRealRos2BagGivesItsRos1BagsSamples) {
  const std::filesystem::path data = GYROCAL_SHARED_DATA;
  const auto folder = data / "ros2_imu_jackal_robot_localization_test2";
  if (!std::filesystem::exists(folder)) GTEST_SKIP() << "the real bags are not at " << data;
  auto two = read_log_topic(folder, "/imu/data", LogGroup::kGyro);
  auto one = read_log_topic(data / "ros1_imu_jackal_robot_localization_test2.bag", "/imu/data",
                            LogGroup::kGyro);
  ASSERT_TRUE(two.ok()) << two.error().message;
  ASSERT_TRUE(one.ok()) << one.error().message;
  ASSERT_EQ(two->samples.size(), 3061u);
  ASSERT_EQ(one->samples.size(), 3061u);
  for (size_t i = 0; i < 3061; ++i) {
    ASSERT_NEAR(one->samples[i].t_s, two->samples[i].t_s, 1e-9) << i;
    ASSERT_EQ(one->samples[i].gyro_dps, two->samples[i].gyro_dps) << i;
    ASSERT_EQ(one->samples[i].accel_g, two->samples[i].accel_g) << i;
  }
}

}  // namespace
}  // namespace gyrocal
