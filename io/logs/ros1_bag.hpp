// A ROS 1 bag (.bag, format 2.0), read by its documented format (wiki.ros.org/Bags/Format/2.0):
// records of a header (name=value fields, `op` among them) and data; chunks of connection and
// message records, uncompressed, bz2 or lz4. Every chunk is read in file order, so a bag whose
// recording was cut (no index) is read as far as it goes, with a note.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "core/base/result.hpp"

namespace gyrocal {

struct BagConnection {
  uint32_t id = 0;
  std::string topic, type;             // "/imu/data", "sensor_msgs/Imu"
  size_t count = 0;                    // its messages
  uint64_t first_ns = 0, last_ns = 0;  // their record times
};

class Ros1Bag {
 public:
  // The bag's bytes, named `path` in errors: every connection and its message count.
  static Result<Ros1Bag> parse(std::string bytes, const std::string& path);
  static Result<Ros1Bag> read(const std::string& path);

  const std::vector<BagConnection>& connections() const { return connections_; }
  const BagConnection* connection(std::string_view topic) const;
  // Every message of `topic`, in file order: its record time (ns) and its serialized bytes.
  Status for_each(const std::string& topic,
                  const std::function<void(uint64_t time_ns, std::string_view data)>& visit) const;
  const std::vector<std::string>& notes() const { return notes_; }

 private:
  std::string bytes_, path_;
  std::vector<BagConnection> connections_;
  std::vector<std::string> notes_;
};

// Whether bytes start as a ROS 1 bag does.
bool is_ros1_bag(std::string_view head);

}  // namespace gyrocal
