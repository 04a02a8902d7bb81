// An MCAP file (.mcap, ROS 2's default bag storage since Iron), read by the MCAP
// specification (mcap.dev/spec): records of an opcode and a length; schemas, channels and
// messages, in chunks uncompressed, zstd or lz4. Every record is read in file order, so a file
// whose writing was cut off (no summary, no closing magic) is read as far as it goes.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "core/base/result.hpp"

namespace gyrocal {

struct McapChannel {
  uint16_t id = 0;
  std::string topic;             // "/imu/data_raw"
  std::string type;              // its schema's name: "sensor_msgs/msg/Imu"
  std::string message_encoding;  // "cdr" for ROS 2
  size_t count = 0;
  uint64_t first_ns = 0, last_ns = 0;  // their log times
};

class Mcap {
 public:
  static Result<Mcap> parse(std::string bytes, const std::string& path);
  static Result<Mcap> read(const std::string& path);

  const std::vector<McapChannel>& channels() const { return channels_; }
  // Every message of `topic`, in file order: its log time (ns) and its bytes.
  Status for_each(const std::string& topic,
                  const std::function<void(uint64_t log_ns, std::string_view data)>& visit) const;
  const std::vector<std::string>& notes() const { return notes_; }

 private:
  std::string bytes_, path_;
  std::vector<McapChannel> channels_;
  std::vector<std::string> notes_;
};

bool is_mcap(std::string_view head);

}  // namespace gyrocal
