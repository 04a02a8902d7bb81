#include "io/logs/log_file.hpp"

#include <fmt/format.h>

#include <fstream>

#include "core/base/text.hpp"
#include "io/logs/ulog.hpp"

namespace gyrocal {

namespace {

bool carries(const ImuTopicContent& c, LogGroup group) {
  return group == LogGroup::kGyro ? c.gyro : group == LogGroup::kAccel ? c.accel : c.mag;
}

const char* group_name(LogGroup group) {
  return group == LogGroup::kGyro    ? "gyro"
         : group == LogGroup::kAccel ? "accelerometer"
                                     : "magnetometer";
}

}  // namespace

bool is_log_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char head[7] = {};
  in.read(head, sizeof head);
  return in.gcount() == 7 && std::string_view(head, 4) == "ULog" && head[4] == 0x01 &&
         head[5] == 0x12 && head[6] == 0x35;
}

Result<LogListing> list_log(const std::string& path) {
  auto log = ULog::read(path);
  if (!log) return log.error();
  LogListing out;
  out.kind = fmt::format("ULog v{}", log->version());
  out.notes = log->notes();
  for (const ULogTopic& topic : log->topics()) {
    LogTopicInfo info;
    info.label = topic.label();
    info.type = topic.name;
    info.count = topic.messages.size();
    info.content = imu_content(*log, topic);
    const ULogFormat& format = log->format_of(topic);
    if (const ULogField* time = format.field("timestamp"); time && info.count >= 2) {
      const auto first = ULog::number(log->payload(topic.messages.front(), format), *time);
      const auto last = ULog::number(log->payload(topic.messages.back(), format), *time);
      if (first && last && *last > *first) {
        info.duration_s = (*last - *first) * 1e-6;
        info.rate_hz = static_cast<double>(info.count - 1) / info.duration_s;
      }
    }
    out.topics.push_back(std::move(info));
  }
  return out;
}

Result<LogRecord> read_log_topic(const std::string& path, const std::string& topic,
                                 LogGroup group) {
  auto log = ULog::read(path);
  if (!log) return log.error();
  const ULogTopic* chosen = nullptr;
  if (!topic.empty()) {
    chosen = log->topic(topic);
    if (!chosen) {
      std::vector<std::string> imu;
      for (const ULogTopic& t : log->topics())
        if (imu_content(*log, t).any()) imu.push_back(t.label());
      return bad_input(fmt::format(
          "{}: no topic {}{}", path, topic,
          imu.empty() ? " (and no IMU topic at all)" : "; its IMU topics: " + joined(imu)));
    }
  } else {
    std::vector<const ULogTopic*> candidates;
    for (const ULogTopic& t : log->topics())
      if (!t.messages.empty() && carries(imu_content(*log, t), group)) candidates.push_back(&t);
    if (candidates.empty())
      return bad_input(
          fmt::format("{}: no topic with the {}'s readings (--list shows what the "
                      "log holds)",
                      path, group_name(group)));
    if (candidates.size() > 1) {
      std::vector<std::string> names;
      for (const ULogTopic* t : candidates)
        names.push_back(fmt::format("{} ({} messages)", t->label(), t->messages.size()));
      return bad_input(
          fmt::format("{}: several topics carry the {}'s readings: {}; choose one "
                      "with --topic",
                      path, group_name(group), joined(names)));
    }
    chosen = candidates.front();
  }
  auto samples = ulog_topic_samples(*log, *chosen, path);
  if (!samples) return samples.error();
  LogRecord out;
  out.topic = chosen->label();
  out.samples = std::move(samples->samples);
  out.content = samples->content;
  out.notes = log->notes();
  out.notes.insert(out.notes.end(), samples->notes.begin(), samples->notes.end());
  return out;
}

}  // namespace gyrocal
