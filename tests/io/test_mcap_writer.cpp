// The MCAP gyrocal writes (record --format mcap): read back by gyrocal's reader as the samples
// written; laid out as the specification says (every summary offset, chunk index and message
// index where it points, the statistics and the footer's CRC true); declared as the ROS 2
// fixture bags declare theirs; and, cut off before it is committed, read as far as it went.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <zlib.h>

#include <cmath>
#include <filesystem>
#include <map>

#include "io/files/atomic_file.hpp"
#include "io/logs/little_endian.hpp"
#include "io/logs/log_file.hpp"
#include "io/logs/mcap.hpp"
#include "io/logs/mcap_writer.hpp"
#include "tests/support/test_support.hpp"

namespace gyrocal {
namespace {

// 30 s at 200 Hz: the magnetometer at a quarter of the rate, the temperature at a tenth, one
// gyro reading missing.
std::vector<Sample> samples() {
  std::vector<Sample> out;
  for (int i = 0; i < 6000; ++i) {
    Sample s;
    s.t_s = 5 + i / 200.0;
    s.gyro_dps = Eigen::Vector3d(10 * std::sin(i * 0.01), -200.5 + 1e-3 * i, 0.125);
    s.accel_g = Eigen::Vector3d(0.01, -0.02 * std::cos(i * 0.02), 1.0);
    s.mag =
        i % 4 == 0 ? Eigen::Vector3d(20 + 0.1 * i, -5, 40) : Eigen::Vector3d::Constant(kNoReading);
    s.temp_c = i % 10 == 0 ? 25 + 0.001 * i : kNoReading;
    if (i == 77) s.gyro_dps.setConstant(kNoReading);
    out.push_back(s);
  }
  return out;
}

std::string write(const testing::TempDir& dir, const std::string& name, bool commit) {
  McapSampleWriter w;
  const std::string path = dir / name;
  EXPECT_TRUE(w.open(path, {.accel = true, .mag = true, .temp = true}).ok());
  for (const Sample& s : samples()) EXPECT_TRUE(w.write(s).ok());
  if (!commit) {
    // What a crash leaves: the .part file as it is.
    std::filesystem::copy_file(path + ".part", path + ".cut");
    return path + ".cut";
  }
  const Status committed = w.commit();
  EXPECT_TRUE(committed.ok()) << committed.error().message;
  EXPECT_FALSE(std::filesystem::exists(path + ".part"));
  return path;
}

TEST(McapWriter, ReadsBackAsTheSamplesWritten) {
  testing::TempDir dir;
  const std::string path = write(dir, "s.mcap", true);
  auto imu = read_log_topic(path, kMcapImuTopic, LogGroup::kGyro);
  ASSERT_TRUE(imu.ok()) << imu.error().message;
  const std::vector<Sample> want = samples();
  ASSERT_EQ(imu->samples.size(), want.size());
  for (size_t i = 0; i < want.size(); ++i) {
    const Sample& got = imu->samples[i];
    EXPECT_NEAR(got.t_s, want[i].t_s, 1e-9) << i;  // the header stamp, to the nanosecond
    if (i == 77) {
      EXPECT_FALSE(has_reading(got.gyro_dps));
      continue;
    }
    EXPECT_LT((got.gyro_dps - want[i].gyro_dps).norm(), 1e-12) << i;
    EXPECT_LT((got.accel_g - want[i].accel_g).norm(), 1e-14) << i;
  }
  auto mag = read_log_topic(path, kMcapMagTopic, LogGroup::kMag);
  ASSERT_TRUE(mag.ok()) << mag.error().message;
  ASSERT_EQ(mag->samples.size(), want.size() / 4);
  EXPECT_LT((mag->samples[3].mag - want[12].mag).norm(), 1e-9);
  auto temp = read_log_topic(path, kMcapTemperatureTopic, LogGroup::kTemp);
  ASSERT_TRUE(temp.ok()) << temp.error().message;
  ASSERT_EQ(temp->samples.size(), want.size() / 10);
  EXPECT_DOUBLE_EQ(temp->samples[7].temp_c, want[70].temp_c);
  EXPECT_NEAR(temp->samples[7].t_s, want[70].t_s, 1e-9);
  // Nothing to note but the missing reading.
  ASSERT_EQ(imu->notes.size(), 1u) << imu->notes[0];
  EXPECT_NE(imu->notes[0].find("1 of /imu/data_raw's messages miss a reading"), std::string::npos);
}

uint64_t le_at(const std::string& b, uint64_t at, size_t width) {
  EXPECT_LE(at + width, b.size());
  return at + width <= b.size() ? little_endian(b, static_cast<size_t>(at), width) : 0;
}

TEST(McapWriter, EverySummaryRecordPointsWhereTheSpecificationSays) {
  testing::TempDir dir;
  const std::string path = write(dir, "s.mcap", true);
  const std::string b = *read_file(path);
  const std::string magic("\x89MCAP0\r\n", 8);
  ASSERT_EQ(b.substr(0, 8), magic);
  ASSERT_EQ(b.substr(b.size() - 8), magic);
  // The footer: 0x02, length 20, summary start, summary offset start, CRC.
  const size_t footer = b.size() - 8 - 29;
  ASSERT_EQ(b[footer], '\x02');
  EXPECT_EQ(le_at(b, footer + 1, 8), 20u);
  const uint64_t summary = le_at(b, footer + 9, 8), offsets = le_at(b, footer + 17, 8);
  const auto crc = static_cast<uint32_t>(
      crc32(0, reinterpret_cast<const Bytef*>(b.data() + summary), footer + 25 - summary));
  EXPECT_EQ(le_at(b, footer + 25, 4), crc);
  // Each summary offset names a group of records of its opcode.
  std::map<uint8_t, std::pair<uint64_t, uint64_t>> groups;
  for (uint64_t at = offsets; at < footer; at += 9 + le_at(b, at + 1, 8)) {
    ASSERT_EQ(b[at], '\x0E');
    const auto op = static_cast<uint8_t>(b[at + 9]);
    groups[op] = {le_at(b, at + 10, 8), le_at(b, at + 18, 8)};
    EXPECT_EQ(static_cast<uint8_t>(b[groups[op].first]), op);
  }
  for (uint8_t op : {0x03, 0x04, 0x0B, 0x08}) EXPECT_TRUE(groups.count(op)) << int(op);
  // Statistics: every message counted, by channel.
  const uint64_t stats = groups[0x0B].first + 9;
  EXPECT_EQ(le_at(b, stats, 8), 6000u + 1500u + 600u);
  // Each chunk index: a chunk record there, of that length, its message indexes after it.
  size_t chunks = 0;
  for (uint64_t at = groups[0x08].first; at < groups[0x08].first + groups[0x08].second;
       at += 9 + le_at(b, at + 1, 8), ++chunks) {
    ASSERT_EQ(b[at], '\x08');
    const uint64_t chunk = le_at(b, at + 25, 8), length = le_at(b, at + 33, 8);
    ASSERT_EQ(b[chunk], '\x06');
    EXPECT_EQ(9 + le_at(b, chunk + 1, 8), length);
    const uint64_t map_bytes = le_at(b, at + 41, 4);
    ASSERT_EQ(map_bytes, 3u * 10u);  // a message index for each of the three channels
    for (uint64_t e = at + 45; e < at + 45 + map_bytes; e += 10)
      EXPECT_EQ(b[le_at(b, e + 2, 8)], '\x07');
    EXPECT_EQ(le_at(b, at + 45 + map_bytes, 8) > 0, true);  // message index length
  }
  EXPECT_GE(chunks, 30u);  // a chunk a second at most
}

// A finished file is read from its summary: the same channels and counts as a read of every
// record, and the chunks then read once. A chunk damaged in such a file is found as it is
// read, an error naming its byte; a summary whose CRC is wrong is not trusted (every record
// is read, and the damaged chunk found there).
TEST(McapWriter, TheSummaryGivesWhatEveryRecordGives) {
  testing::TempDir dir;
  const std::string path = write(dir, "s.mcap", true);
  auto full = Mcap::read(path, McapIndex::kFull);
  auto summary = Mcap::read(path, McapIndex::kSummary);
  ASSERT_TRUE(full.ok() && summary.ok());
  ASSERT_EQ(full->channels().size(), summary->channels().size());
  for (size_t i = 0; i < full->channels().size(); ++i) {
    const McapChannel &a = full->channels()[i], &b = summary->channels()[i];
    EXPECT_EQ(a.topic, b.topic);
    EXPECT_EQ(a.type, b.type);
    EXPECT_EQ(a.message_encoding, b.message_encoding);
    EXPECT_EQ(a.count, b.count) << a.topic;
  }
  size_t visited = 0;
  ASSERT_TRUE(
      summary->for_each(kMcapImuTopic, [&](uint64_t, std::string_view) { ++visited; }).ok());
  EXPECT_EQ(visited, full->channels().front().count);
  EXPECT_TRUE(summary->notes().empty());

  // A byte of the second chunk's compressed records flipped.
  auto bytes = read_file(path);
  ASSERT_TRUE(bytes.ok());
  const size_t first = 8 + 9 + little_endian(*bytes, 9, 8);  // after the header record
  size_t chunk = first, seen = 0;
  while (seen < 2) {
    if ((*bytes)[chunk] == 0x06 && ++seen == 2) break;
    chunk += 9 + little_endian(*bytes, chunk + 1, 8);
  }
  std::string damaged = *bytes;
  damaged[chunk + 9 + 100] ^= 0x5A;
  testing::write_text(dir / "d.mcap", damaged);
  auto read = read_log_topic(dir / "d.mcap", kMcapImuTopic, LogGroup::kGyro);
  ASSERT_FALSE(read.ok());
  EXPECT_NE(read.error().message.find(fmt::format("the chunk at byte {}", chunk)),
            std::string::npos)
      << read.error().message;
  // The footer's summary CRC wrong as well: the summary is not used, the parse finds the chunk.
  damaged[damaged.size() - 8 - 4] ^= 0x01;
  testing::write_text(dir / "e.mcap", damaged);
  auto untrusted = Mcap::read(dir / "e.mcap", McapIndex::kSummary);
  ASSERT_FALSE(untrusted.ok());
  EXPECT_NE(untrusted.error().message.find(fmt::format("the chunk at byte {}", chunk)),
            std::string::npos);
}

TEST(McapWriter, DeclaresItsTopicsAsRos2BagsDo) {
  testing::TempDir dir;
  auto ours = Mcap::read(write(dir, "s.mcap", true));
  ASSERT_TRUE(ours.ok());
  std::map<std::string, std::string> types;
  for (const McapChannel& c : ours->channels()) {
    types[c.topic] = c.type;
    EXPECT_EQ(c.message_encoding, "cdr");
  }
  EXPECT_EQ(types[kMcapImuTopic], "sensor_msgs/msg/Imu");
  EXPECT_EQ(types[kMcapMagTopic], "sensor_msgs/msg/MagneticField");
  EXPECT_EQ(types[kMcapTemperatureTopic], "sensor_msgs/msg/Temperature");
  const std::string fixture =
      std::string(GYROCAL_SHARED_DATA) + "/ros2_imu_mag_phidgets_upside_down_imu_tools.mcap";
  if (!std::filesystem::exists(fixture)) GTEST_SKIP() << fixture << " is not here";
  auto theirs = Mcap::read(fixture);
  ASSERT_TRUE(theirs.ok());
  for (const McapChannel& c : theirs->channels()) {
    EXPECT_EQ(types.at(c.topic), c.type) << c.topic;  // the same topics, of the same types
    EXPECT_EQ(c.message_encoding, "cdr");
  }
  // Both begin with a header of ROS 2's profile: opcode 0x01, its length, "ros2".
  const std::string theirs_head = read_file(fixture)->substr(8, 17);
  const std::string our_head = read_file(dir / "s.mcap")->substr(8, 17);
  EXPECT_EQ(theirs_head[0], '\x01');
  EXPECT_EQ(theirs_head.substr(9), our_head.substr(9));
  EXPECT_EQ(our_head.substr(9), std::string("\x04\0\0\0ros2", 8));
}

TEST(McapWriter, ACutOffRecordingKeepsItsWholeChunks) {
  testing::TempDir dir;
  const std::string cut = write(dir, "c.mcap", false);
  auto imu = read_log_topic(cut, kMcapImuTopic, LogGroup::kGyro);
  ASSERT_TRUE(imu.ok()) << imu.error().message;
  // Everything but the chunk in hand: at most a second.
  EXPECT_GE(imu->samples.size(), 6000u - 200u);
  EXPECT_LT(imu->samples.size(), 6000u);
  bool noted = false;
  for (const std::string& n : imu->notes) noted = noted || n.find("cut off") != std::string::npos;
  EXPECT_TRUE(noted);
}

TEST(McapWriter, AGyroAloneIsReadAsAGyroAloneWithNothingMissing) {
  testing::TempDir dir;
  McapSampleWriter w;
  ASSERT_TRUE(w.open(dir / "g.mcap", {}).ok());
  for (const Sample& s : samples()) ASSERT_TRUE(w.write(s).ok());
  ASSERT_TRUE(w.commit().ok());
  auto imu = read_log_topic(dir / "g.mcap", "", LogGroup::kGyro);
  ASSERT_TRUE(imu.ok()) << imu.error().message;
  EXPECT_TRUE(imu->content.gyro);
  EXPECT_FALSE(imu->content.accel);
  ASSERT_EQ(imu->notes.size(), 1u);  // the one gyro reading missing, only
  EXPECT_NE(imu->notes[0].find("1 of /imu/data_raw's messages miss a reading"), std::string::npos)
      << imu->notes[0];
}

TEST(McapWriter, ATimeBeforeZeroIsRefusedNamingTheFile) {
  testing::TempDir dir;
  McapSampleWriter w;
  ASSERT_TRUE(w.open(dir / "n.mcap", {}).ok());
  Sample s;
  s.t_s = -1;
  const Status written = w.write(s);
  ASSERT_FALSE(written.ok());
  EXPECT_NE(written.error().message.find("n.mcap"), std::string::npos);
  w.abandon();
  EXPECT_FALSE(std::filesystem::exists(dir / "n.mcap.part"));
}

}  // namespace
}  // namespace gyrocal
