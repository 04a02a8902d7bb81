// Writes samples as a ROS 2 MCAP recording (mcap.dev/spec), the way `ros2 bag record` would
// have: the gyro and accelerometer as sensor_msgs/msg/Imu on /imu/data_raw, the magnetometer
// as sensor_msgs/msg/MagneticField on /imu/mag, the temperature as sensor_msgs/msg/Temperature
// on /imu/temperature, in ROS's units (rad/s, m/s², tesla, °C), CDR with
// their ros2msg schemas, so Foxglove, PlotJuggler and `ros2 bag` open it. Messages go into
// zstd chunks, each with its CRC and message indexes; the summary (statistics, chunk indexes)
// and the footer close the file. It is written as NAME.part, whole chunks at a time, and
// renamed when committed: a recording cut off (a crash, an unplugged device) keeps every chunk
// written, which gyrocal's MCAP reader reads as far as it goes.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/base/result.hpp"
#include "core/base/sample.hpp"

namespace gyrocal {

inline constexpr const char* kMcapImuTopic = "/imu/data_raw";
inline constexpr const char* kMcapMagTopic = "/imu/mag";
inline constexpr const char* kMcapTemperatureTopic = "/imu/temperature";

class McapSampleWriter {
 public:
  McapSampleWriter() = default;
  McapSampleWriter(const McapSampleWriter&) = delete;
  McapSampleWriter& operator=(const McapSampleWriter&) = delete;
  ~McapSampleWriter();

  // Channels: the accelerometer absent is written absent in every Imu message (its covariance
  // −1); the magnetometer's and the temperature's topics are there only with their groups.
  Status open(const std::string& final_path, const Channels& channels);
  // Samples in time order, t_s ≥ 0 (a ROS time): a sample without a magnetometer reading
  // writes no MagneticField message, one without a temperature no Temperature message.
  Status write(const Sample& s);
  Status commit();  // the last chunk, the summary, fsync, rename into place
  void abandon();   // close and remove the .part file

 private:
  struct IndexEntry {
    uint64_t log_ns, offset;
  };
  struct ChunkIndex {
    uint64_t start_ns, end_ns, offset, length, uncompressed, compressed;
    std::vector<std::pair<uint16_t, uint64_t>> message_index_offsets;
    uint64_t message_index_length;
  };
  void message(uint16_t channel, uint64_t log_ns, const std::string& data);
  Status append(const std::string& bytes);
  Status end_chunk();

  int fd_ = -1;
  std::string final_path_, part_path_;
  Channels channels_;
  uint64_t written_ = 0;  // bytes in the file so far
  uint64_t last_ns_ = 0;
  uint32_t sequence_ = 0;
  // The chunk in hand: its records, times and each channel's message offsets in it.
  std::string chunk_;
  uint64_t chunk_start_ns_ = 0, chunk_end_ns_ = 0;
  std::vector<IndexEntry> chunk_index_[4];  // by channel id (1, 2, 3)
  std::vector<ChunkIndex> chunks_;
  uint64_t message_counts_[4] = {0, 0, 0, 0};
  uint64_t first_ns_ = 0;
};

}  // namespace gyrocal
