// A ROS 2 bag in rosbag2's sqlite3 storage (the default before Iron): a folder with its
// metadata.yaml and one or more .db3 files (a split bag, read in the order of their numbers),
// or one .db3 file. Read through Debian's libsqlite3, read-only: tables `topics` (id, name,
// type, serialization_format) and `messages` (topic_id, timestamp, data, in CDR).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "core/base/result.hpp"

namespace gyrocal {

struct Rosbag2Topic {
  std::string name, type, serialization_format;
  size_t count = 0;
  uint64_t first_ns = 0, last_ns = 0;
};

class Rosbag2Sqlite {
 public:
  // `path`: the bag's folder or one of its .db3 files.
  static Result<Rosbag2Sqlite> open(const std::string& path);

  const std::vector<Rosbag2Topic>& topics() const { return topics_; }
  // Every message of `topic`, file by file in time order: its time (ns) and its bytes.
  Status for_each(const std::string& topic,
                  const std::function<void(uint64_t time_ns, std::string_view data)>& visit) const;
  const std::vector<std::string>& notes() const { return notes_; }

 private:
  std::vector<std::string> files_;
  std::vector<Rosbag2Topic> topics_;
  std::vector<std::string> notes_;
};

// Whether `path` is a folder holding .db3 files, a rosbag2 sqlite3 bag.
bool is_rosbag2_folder(const std::string& path);
// Whether bytes start as an SQLite database file does (a .db3 file alone).
bool is_sqlite(std::string_view head);

}  // namespace gyrocal
