// An MCAP file (.mcap, ROS 2's default bag storage since Iron), read by the MCAP
// specification (mcap.dev/spec): records of an opcode and a length; schemas, channels and
// messages, in chunks uncompressed, zstd or lz4. Every record is read in file order, so a file
// whose writing was cut off (no summary, no closing magic) is read as far as it goes. A file is
// read where the records are (io/files/file_window.hpp), never whole: its chunks a few at a
// time, on the cores (io/logs/chunk_pipeline.hpp).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "core/base/result.hpp"
#include "io/files/file_window.hpp"

namespace gyrocal {

struct McapChannel {
  uint16_t id = 0;
  std::string topic;             // "/imu/data_raw"
  std::string type;              // its schema's name: "sensor_msgs/msg/Imu"
  std::string message_encoding;  // "cdr" for ROS 2
  size_t count = 0;
  uint64_t first_ns = 0, last_ns = 0;  // their log times
};

// How much a parse reads before the messages are asked for.
enum class McapIndex {
  kFull,     // every record: the channels' counts and times, every note
  kSummary,  // the summary's channels and counts where the writer closed the file (no times:
             // 0), the records themselves read once, by for_each; else every record
};

class Mcap {
 public:
  static Result<Mcap> parse(std::string bytes, const std::string& path,
                            McapIndex index = McapIndex::kFull);
  static Result<Mcap> read(const std::string& path, McapIndex index = McapIndex::kFull);

  const std::vector<McapChannel>& channels() const { return channels_; }
  // Every message of `topic`, in file order: its log time (ns) and its bytes. An error for a
  // damaged chunk the parse did not read, or a file that can no longer be read. Not for two
  // threads at once (the file's window is one).
  Status for_each(const std::string& topic,
                  const std::function<void(uint64_t log_ns, std::string_view data)>& visit) const;
  // What the reader let pass; from the summary, once for_each has read the records.
  const std::vector<std::string>& notes() const { return notes_; }

 private:
  static Result<Mcap> from(FileWindow file, McapIndex index);

  mutable FileWindow file_;
  std::vector<McapChannel> channels_;
  mutable std::vector<std::string> notes_;
  bool unread_ = false;  // the channels are the summary's: the records are for_each's to check
};

bool is_mcap(std::string_view head);

}  // namespace gyrocal
