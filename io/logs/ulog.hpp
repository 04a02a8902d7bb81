// A PX4 ULog file (.ulg), read by the format's specification (PX4's "ULog File Format", the
// dev guide's log/ulog_file_format.md): its message formats flattened to fields with their
// offsets, its logged topics (a name and an instance: `sensor_gyro:1`), and each topic's data
// messages in file order. Versions 0 and 1, appended data (the flag bits' offsets), dropouts,
// and a damaged stretch skipped to the next sync message, each counted in a note.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/base/result.hpp"

namespace gyrocal {

enum class ULogType {
  kInt8,
  kUInt8,
  kInt16,
  kUInt16,
  kInt32,
  kUInt32,
  kInt64,
  kUInt64,
  kFloat,
  kDouble,
  kBool,
  kChar
};

// One primitive field of a flattened format: `gyro_rad` (3 floats), `nested.x`, `arr[1].y`.
struct ULogField {
  std::string name;
  ULogType type = ULogType::kUInt8;
  size_t offset = 0;  // in the data message's payload, after its msg_id
  size_t count = 1;   // array elements
};

struct ULogFormat {
  std::string name;
  std::vector<ULogField> fields;  // without the _padding fields
  size_t size = 0;                // bytes, padding included
  size_t data_size = 0;           // what a data message holds: without a trailing padding
  const ULogField* field(std::string_view name) const;
};

struct ULogTopic {
  std::string name;
  uint8_t instance = 0;  // the multi_id: sensor_gyro:1
  uint16_t msg_id = 0;
  size_t format = 0;               // into ULog::formats()
  std::vector<uint64_t> messages;  // each data message's payload offset in the file
  std::string label() const;       // "sensor_gyro" or "sensor_gyro:1"
};

class ULog {
 public:
  // The file's bytes, named `path` in the errors and notes. An error when they are not a ULog
  // (the magic), a format does not parse, or the log sets a flag a reader must refuse.
  static Result<ULog> parse(std::string bytes, const std::string& path);
  static Result<ULog> read(const std::string& path);

  int version() const { return version_; }
  const std::vector<ULogFormat>& formats() const { return formats_; }
  const std::vector<ULogTopic>& topics() const { return topics_; }
  const ULogFormat& format_of(const ULogTopic& topic) const { return formats_.at(topic.format); }
  // The topic named "name" (instance 0) or "name:instance"; none when the log has no such.
  const ULogTopic* topic(std::string_view label) const;
  // A data message's payload (its fields from offset 0).
  std::string_view payload(uint64_t offset, const ULogFormat& format) const;
  // What the reader let pass: dropouts, damaged or cut-off messages, unknown topics' data.
  const std::vector<std::string>& notes() const { return notes_; }

  // A field's element `index` as a number; none when the payload is too short for it.
  static std::optional<double> number(std::string_view payload, const ULogField& field,
                                      size_t index = 0);

 private:
  std::string bytes_;
  int version_ = 0;
  std::vector<ULogFormat> formats_;
  std::vector<ULogTopic> topics_;
  std::vector<std::string> notes_;
};

// Whether bytes start as a ULog does (its magic, before the version byte).
bool is_ulog(std::string_view head);

}  // namespace gyrocal
