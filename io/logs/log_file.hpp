// The logs other tools write, read where a CSV goes (docs/logs.md): PX4's ULog. What a log
// holds (its topics, with their counts and rates) and one topic's samples.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "core/base/result.hpp"
#include "core/base/sample.hpp"
#include "io/logs/ulog_imu.hpp"

namespace gyrocal {

// Whether `path` is a log this reader knows, by its first bytes (not its name).
bool is_log_file(const std::string& path);

struct LogTopicInfo {
  std::string label;                   // how --topic names it: "sensor_gyro:1"
  std::string type;                    // its message type: the ULog format's name
  size_t count = 0;                    // messages
  double rate_hz = 0, duration_s = 0;  // from its first and last times (0: fewer than two)
  ImuTopicContent content;             // what gyrocal reads of it
};

struct LogListing {
  std::string kind;  // "ULog v1"
  std::vector<LogTopicInfo> topics;
  std::vector<std::string> notes;  // the reader's (dropouts, damaged messages)
};
Result<LogListing> list_log(const std::string& path);

// Which group of a sample a reading is for.
enum class LogGroup { kGyro, kAccel, kMag, kTemp };
// Whether a topic's messages carry the group.
bool carries(const ImuTopicContent& c, LogGroup group);

// What reading a topic found: the topic read, what its messages carry, the reader's notes.
struct LogTopicRead {
  std::string topic;
  ImuTopicContent content;
  std::vector<std::string> notes;
};

// Each message of `topic` as a sample, in the log's order, handed to `visit` and not kept (a
// long log is then read at the memory of what the caller keeps of it); with no topic named, of
// the one IMU topic that carries `group` (an error naming them when several do, or saying what
// the log holds when none does).
// `expect`, where given, hears first how many messages the topic holds (room to reserve).
Result<LogTopicRead> visit_log_topic(const std::string& path, const std::string& topic,
                                     LogGroup group,
                                     const std::function<void(const Sample&)>& visit,
                                     const std::function<void(size_t messages)>& expect = {});

struct LogRecord : LogTopicRead {
  std::vector<Sample> samples;
};
// The same, the samples kept.
Result<LogRecord> read_log_topic(const std::string& path, const std::string& topic, LogGroup group);

}  // namespace gyrocal
