// The IMU topics of a PX4 ULog as gyrocal's samples: what each topic carries, in PX4's units
// (rad/s, m/s², gauss: docs/logs.md), turned into °/s, g and µT, at the topic's own sample
// time (`timestamp_sample` where the topic has one, else `timestamp`).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "core/base/result.hpp"
#include "core/base/sample.hpp"
#include "io/logs/ulog.hpp"

namespace gyrocal {

// What a topic gives: the groups of a Sample it fills.
struct ImuTopicContent {
  bool gyro = false, accel = false, mag = false, temp = false;
  bool any() const { return gyro || accel || mag || temp; }
};

// The groups `topic` fills, by its name and fields; none for a topic that is not an IMU's.
ImuTopicContent imu_content(const ULog& log, const ULogTopic& topic);

struct TopicRead {
  ImuTopicContent content;
  std::vector<std::string> notes;  // readings missing (NaN), messages without a time
};

// Each message of one topic as a sample, in the log's order (the groups the topic lacks are
// kNoReading), handed to `visit` and not kept; an error when it is no IMU topic.
Result<TopicRead> visit_ulog_topic(const ULog& log, const ULogTopic& topic, const std::string& path,
                                   const std::function<void(const Sample&)>& visit);

}  // namespace gyrocal
