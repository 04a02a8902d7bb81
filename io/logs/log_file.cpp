#include "io/logs/log_file.hpp"

#include <fmt/format.h>

#include <cmath>
#include <fstream>

#include "core/base/text.hpp"
#include "core/base/units.hpp"
#include "io/logs/mcap.hpp"
#include "io/logs/ros1_bag.hpp"
#include "io/logs/ros_messages.hpp"
#include "io/logs/rosbag2_sqlite.hpp"
#include "io/logs/ulog.hpp"

namespace gyrocal {

namespace {

enum class LogKind { kNone, kULog, kRos1Bag, kMcap, kRosbag2Sqlite };
}  // namespace

bool carries(const ImuTopicContent& c, LogGroup group) {
  switch (group) {
    case LogGroup::kGyro:
      return c.gyro;
    case LogGroup::kAccel:
      return c.accel;
    case LogGroup::kMag:
      return c.mag;
    case LogGroup::kTemp:
      return c.temp;
  }
  return false;
}

namespace {

// By the file's first bytes, each format's own magic; a folder by its .db3 files.
LogKind kind_of(const std::string& path) {
  if (is_rosbag2_folder(path)) return LogKind::kRosbag2Sqlite;
  std::ifstream in(path, std::ios::binary);
  char head[16] = {};
  in.read(head, sizeof head);
  const std::string_view bytes(head, static_cast<size_t>(in.gcount()));
  if (is_ulog(bytes)) return LogKind::kULog;
  if (is_ros1_bag(bytes)) return LogKind::kRos1Bag;
  if (is_mcap(bytes)) return LogKind::kMcap;
  if (is_sqlite(bytes)) return LogKind::kRosbag2Sqlite;
  return LogKind::kNone;
}

const char* group_name(LogGroup group) {
  return group == LogGroup::kGyro    ? "gyro"
         : group == LogGroup::kAccel ? "accelerometer"
         : group == LogGroup::kMag   ? "magnetometer"
                                     : "temperature";
}

// The topic `topic` names, or the one IMU topic with messages that carries `group`: its index
// in `topics`, or the error that names what there is.
Result<size_t> choose(const std::vector<LogTopicInfo>& topics, const std::string& topic,
                      LogGroup group, const std::string& path) {
  if (!topic.empty()) {
    for (size_t i = 0; i < topics.size(); ++i)
      if (topics[i].label == topic) return i;
    std::vector<std::string> imu;
    for (const LogTopicInfo& t : topics)
      if (t.content.any()) imu.push_back(t.label);
    return bad_input(fmt::format(
        "{}: no topic {}{}", path, topic,
        imu.empty() ? " (and no IMU topic at all)" : "; its IMU topics: " + joined(imu)));
  }
  std::vector<size_t> candidates;
  for (size_t i = 0; i < topics.size(); ++i)
    if (topics[i].count > 0 && carries(topics[i].content, group)) candidates.push_back(i);
  if (candidates.empty())
    return bad_input(
        fmt::format("{}: no topic with the {}'s readings (--list shows what the log holds)", path,
                    group_name(group)));
  if (candidates.size() > 1) {
    std::vector<std::string> names;
    for (size_t i : candidates)
      names.push_back(fmt::format("{} ({} messages)", topics[i].label, topics[i].count));
    return bad_input(
        fmt::format("{}: several topics carry the {}'s readings: {}; choose one with --topic", path,
                    group_name(group), joined(names)));
  }
  return candidates.front();
}

// --- PX4 ULog ---

LogListing listing_of(const ULog& log) {
  LogListing out;
  out.kind = fmt::format("ULog v{}", log.version());
  out.notes = log.notes();
  for (const ULogTopic& topic : log.topics()) {
    LogTopicInfo info;
    info.label = topic.label();
    info.type = topic.name;
    info.count = topic.messages.size();
    info.content = imu_content(log, topic);
    const ULogFormat& format = log.format_of(topic);
    if (const ULogField* time = format.field("timestamp"); time && info.count >= 2) {
      const auto first = ULog::number(log.payload(topic.messages.front(), format), *time);
      const auto last = ULog::number(log.payload(topic.messages.back(), format), *time);
      if (first && last && *last > *first) {
        info.duration_s = (*last - *first) * 1e-6;
        info.rate_hz = static_cast<double>(info.count - 1) / info.duration_s;
      }
    }
    out.topics.push_back(std::move(info));
  }
  return out;
}

using Visit = std::function<void(const Sample&)>;
using Expect = std::function<void(size_t)>;

Result<LogTopicRead> visit_ulog(const std::string& path, const std::string& topic, LogGroup group,
                                const Visit& visit, const Expect& expect) {
  auto log = ULog::read(path);
  if (!log) return log.error();
  const LogListing listing = listing_of(*log);
  auto chosen = choose(listing.topics, topic, group, path);
  if (!chosen) return chosen.error();
  if (expect) expect(listing.topics.at(*chosen).count);
  auto read = visit_ulog_topic(*log, log->topics().at(*chosen), path, visit);
  if (!read) return read.error();
  LogTopicRead out;
  out.topic = listing.topics.at(*chosen).label;
  out.content = read->content;
  out.notes = log->notes();
  out.notes.insert(out.notes.end(), read->notes.begin(), read->notes.end());
  return out;
}

// --- ROS bags: ROS 1's, and ROS 2's in MCAP ---

constexpr double kMicroteslaPerTesla = 1e6;

// The ROS messages gyrocal reads, by their type's name in ROS 1 and in ROS 2.
ImuTopicContent ros_content(const std::string& type) {
  if (type == "sensor_msgs/Imu" || type == "sensor_msgs/msg/Imu")
    return {.gyro = true, .accel = true};
  if (type == "sensor_msgs/MagneticField" || type == "sensor_msgs/msg/MagneticField")
    return {.mag = true};
  if (type == "sensor_msgs/Temperature" || type == "sensor_msgs/msg/Temperature")
    return {.temp = true};
  return {};
}

LogTopicInfo topic_info(const std::string& topic, const std::string& type, size_t count,
                        uint64_t first_ns, uint64_t last_ns) {
  LogTopicInfo info;
  info.label = topic;
  info.type = type;
  info.count = count;
  info.content = ros_content(type);
  if (count >= 2 && last_ns > first_ns) {
    info.duration_s = static_cast<double>(last_ns - first_ns) * 1e-9;
    info.rate_hz = static_cast<double>(count - 1) / info.duration_s;
  }
  return info;
}

LogListing listing_of(const Ros1Bag& bag) {
  LogListing out;
  out.kind = "ROS 1 bag";
  out.notes = bag.notes();
  for (const BagConnection& c : bag.connections())
    out.topics.push_back(topic_info(c.topic, c.type, c.count, c.first_ns, c.last_ns));
  return out;
}

LogListing listing_of(const Mcap& mcap) {
  LogListing out;
  out.kind = "MCAP";
  out.notes = mcap.notes();
  for (const McapChannel& c : mcap.channels()) {
    LogTopicInfo info = topic_info(c.topic, c.type, c.count, c.first_ns, c.last_ns);
    if (c.message_encoding != "cdr") info.content = {};  // not ROS 2's serialization
    out.topics.push_back(std::move(info));
  }
  return out;
}

LogListing listing_of(const Rosbag2Sqlite& bag) {
  LogListing out;
  out.kind = "ROS 2 bag (sqlite3)";
  out.notes = bag.notes();
  for (const Rosbag2Topic& t : bag.topics()) {
    LogTopicInfo info = topic_info(t.name, t.type, t.count, t.first_ns, t.last_ns);
    if (t.serialization_format != "cdr") info.content = {};
    out.topics.push_back(std::move(info));
  }
  return out;
}

// How one serialization decodes each message gyrocal reads.
struct RosDecoders {
  std::optional<RosImu> (*imu)(std::string_view);
  std::optional<RosMagneticField> (*mag)(std::string_view);
  std::optional<RosTemperature> (*temp)(std::string_view);
};
constexpr RosDecoders kRos1Decoders{ros1_imu, ros1_magnetic_field, ros1_temperature};
constexpr RosDecoders kRos2Decoders{ros2_imu, ros2_magnetic_field, ros2_temperature};

// A ROS topic's messages as samples, each decoded as its type says.
template <class Bag>
Result<LogTopicRead> visit_ros_topic(const Bag& bag, const LogListing& listing,
                                     const std::string& path, const std::string& topic,
                                     LogGroup group, const RosDecoders& decode, const Visit& visit,
                                     const Expect& expect) {
  auto chosen = choose(listing.topics, topic, group, path);
  if (!chosen) return chosen.error();
  const LogTopicInfo& info = listing.topics.at(*chosen);
  if (!info.content.any())
    return bad_input(
        fmt::format("{}: topic {} is a {}, not an IMU's (sensor_msgs Imu, "
                    "MagneticField, Temperature)",
                    path, info.label, info.type));
  if (expect) expect(info.count);
  LogTopicRead out;
  out.topic = info.label;
  out.content = info.content;
  const bool imu = info.content.gyro, temperature = info.content.temp && !imu;
  int64_t visited = 0, undecodable = 0, missing = 0, unstamped = 0, accel_missing = 0,
          gyro_missing = 0;
  Status read = bag.for_each(info.label, [&](uint64_t time_ns, std::string_view data) {
    Sample s;
    s.gyro_dps = s.accel_g = s.mag = Eigen::Vector3d::Constant(kNoReading);
    s.temp_c = kNoReading;
    double stamp = 0;
    if (imu) {
      const auto m = decode.imu(data);
      if (!m) return void(++undecodable);
      stamp = m->stamp_s;
      s.gyro_dps = m->gyro_rad_s * kDegPerRad;
      s.accel_g = m->accel_mps2 / kMps2PerG;
    } else if (temperature) {
      const auto m = decode.temp(data);
      if (!m) return void(++undecodable);
      stamp = m->stamp_s;
      s.temp_c = std::isfinite(m->temperature_c) ? m->temperature_c : kNoReading;
    } else {
      const auto m = decode.mag(data);
      if (!m) return void(++undecodable);
      stamp = m->stamp_s;
      s.mag = m->field_t * kMicroteslaPerTesla;
    }
    for (Eigen::Vector3d* values : {&s.gyro_dps, &s.accel_g, &s.mag})
      if (!values->allFinite()) values->setConstant(kNoReading);
    missing += imu           ? !has_reading(s.gyro_dps) || !has_reading(s.accel_g)
               : temperature ? !has_reading(s.temp_c)
                             : !has_reading(s.mag);
    accel_missing += imu && !has_reading(s.accel_g);
    gyro_missing += imu && !has_reading(s.gyro_dps);
    // The message's own stamp; the bag's time where the driver set none.
    unstamped += !(stamp > 0) && time_ns != 0;  // a stamp of 0 at log time 0 agrees
    s.t_s = stamp > 0 ? stamp : static_cast<double>(time_ns) * 1e-9;
    ++visited;
    visit(s);
  });
  if (!read) return read.error();
  out.notes = bag.notes();
  if (undecodable > 0)
    out.notes.push_back(fmt::format("{} of {}'s messages do not decode as a {}: left out",
                                    undecodable, info.label, info.type));
  // An Imu topic whose every message says it has no acceleration (covariance −1: a gyro
  // alone) carries no accelerometer; its absence then is no reading missed.
  if (imu && accel_missing == visited && visited > 0) {
    out.content.accel = false;
    missing = gyro_missing;
  }
  if (missing > 0)
    out.notes.push_back(fmt::format("{} of {}'s messages miss a reading (NaN): skipped for it",
                                    missing, info.label));
  if (unstamped > 0)
    out.notes.push_back(fmt::format("{} of {}'s messages have no header stamp: timed by the bag",
                                    unstamped, info.label));
  return out;
}

Result<LogTopicRead> visit_bag(const std::string& path, const std::string& topic, LogGroup group,
                               const Visit& visit, const Expect& expect) {
  auto bag = Ros1Bag::read(path);
  if (!bag) return bag.error();
  return visit_ros_topic(*bag, listing_of(*bag), path, topic, group, kRos1Decoders, visit, expect);
}

Result<LogTopicRead> visit_mcap(const std::string& path, const std::string& topic, LogGroup group,
                                const Visit& visit, const Expect& expect) {
  // The channels from the summary: the chunks then decompressed once, as they are read.
  auto mcap = Mcap::read(path, McapIndex::kSummary);
  if (!mcap) return mcap.error();
  return visit_ros_topic(*mcap, listing_of(*mcap), path, topic, group, kRos2Decoders, visit,
                         expect);
}

Result<LogTopicRead> visit_rosbag2(const std::string& path, const std::string& topic,
                                   LogGroup group, const Visit& visit, const Expect& expect) {
  auto bag = Rosbag2Sqlite::open(path);
  if (!bag) return bag.error();
  return visit_ros_topic(*bag, listing_of(*bag), path, topic, group, kRos2Decoders, visit, expect);
}

}  // namespace

bool is_log_file(const std::string& path) {
  return kind_of(path) != LogKind::kNone;
}

Result<LogListing> list_log(const std::string& path) {
  switch (kind_of(path)) {
    case LogKind::kULog: {
      auto log = ULog::read(path);
      if (!log) return log.error();
      return listing_of(*log);
    }
    case LogKind::kRos1Bag: {
      auto bag = Ros1Bag::read(path);
      if (!bag) return bag.error();
      return listing_of(*bag);
    }
    case LogKind::kMcap: {
      auto mcap = Mcap::read(path);
      if (!mcap) return mcap.error();
      return listing_of(*mcap);
    }
    case LogKind::kRosbag2Sqlite: {
      auto bag = Rosbag2Sqlite::open(path);
      if (!bag) return bag.error();
      return listing_of(*bag);
    }
    case LogKind::kNone:
      break;
  }
  return bad_input(
      path + ": not a log this gyrocal reads (a PX4 ULog, a ROS 1 or ROS 2 bag: docs/logs.md)");
}

Result<LogTopicRead> visit_log_topic(const std::string& path, const std::string& topic,
                                     LogGroup group,
                                     const std::function<void(const Sample&)>& visit,
                                     const std::function<void(size_t messages)>& expect) {
  switch (kind_of(path)) {
    case LogKind::kULog:
      return visit_ulog(path, topic, group, visit, expect);
    case LogKind::kRos1Bag:
      return visit_bag(path, topic, group, visit, expect);
    case LogKind::kMcap:
      return visit_mcap(path, topic, group, visit, expect);
    case LogKind::kRosbag2Sqlite:
      return visit_rosbag2(path, topic, group, visit, expect);
    case LogKind::kNone:
      break;
  }
  return bad_input(
      path + ": not a log this gyrocal reads (a PX4 ULog, a ROS 1 or ROS 2 bag: docs/logs.md)");
}

Result<LogRecord> read_log_topic(const std::string& path, const std::string& topic,
                                 LogGroup group) {
  LogRecord out;
  auto read = visit_log_topic(
      path, topic, group, [&](const Sample& s) { out.samples.push_back(s); },
      [&](size_t messages) { out.samples.reserve(messages); });
  if (!read) return read.error();
  static_cast<LogTopicRead&>(out) = std::move(*read);
  return out;
}

}  // namespace gyrocal
