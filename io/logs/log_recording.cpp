#include "io/logs/log_recording.hpp"

#include <fmt/format.h>

#include <algorithm>

#include "core/base/text.hpp"
#include "io/logs/log_file.hpp"

namespace gyrocal {

namespace {

// The group as its source option names it: topic=, accel_topic=, mag_topic=, temp_topic=.
const char* group_name(LogGroup group) {
  return group == LogGroup::kGyro    ? "gyro"
         : group == LogGroup::kAccel ? "accel"
         : group == LogGroup::kMag   ? "mag"
                                     : "temp";
}

// The topic to read for `group`: the one named, else the one with messages that carries it
// (none when there is none and the group is optional).
Result<std::string> topic_for(const LogListing& listing, const std::string& named, LogGroup group,
                              bool optional, const std::string& path,
                              const std::string& option_prefix) {
  if (!named.empty()) return named;
  std::vector<std::string> names;
  for (const LogTopicInfo& t : listing.topics)
    if (t.count > 0 && carries(t.content, group)) names.push_back(t.label);
  if (names.size() == 1) return names.front();
  const std::string option =
      group == LogGroup::kGyro ? "topic" : std::string(group_name(group)) + "_topic";
  if (names.empty()) {
    if (optional) return std::string();
    return bad_input(
        fmt::format("{}: no topic with the gyro's readings (gyrocal noise {} --list "
                    "shows what the log holds)",
                    path, path));
  }
  return bad_input(
      fmt::format("{}: several topics carry the {}'s readings: {}; choose one with "
                  "{}{}=TOPIC",
                  path, group_name(group), joined(names), option_prefix, option));
}

// Puts each of `readings`' `group` on the first sample at or after it that has none yet,
// within two sample periods; returns how many found no sample.
size_t place_readings(std::vector<Sample>& samples, const std::vector<Sample>& readings,
                      LogGroup group) {
  if (samples.empty()) return readings.size();
  const double span = samples.back().t_s - samples.front().t_s;
  const double period = samples.size() > 1 ? span / static_cast<double>(samples.size() - 1) : 0;
  // The group's first value stands for it: has_reading() reads it, and it is copied whole.
  auto first_of = [&](Sample& s) -> double* {
    return group == LogGroup::kAccel ? s.accel_g.data()
           : group == LogGroup::kMag ? s.mag.data()
                                     : &s.temp_c;
  };
  const int width = group == LogGroup::kTemp ? 1 : 3;
  size_t left_out = 0, k = 0;
  for (Sample r : readings) {
    const double* value = first_of(r);
    if (!has_reading(*value)) continue;
    while (k < samples.size() && samples[k].t_s < r.t_s) ++k;
    size_t at = k;
    while (at < samples.size() && has_reading(*first_of(samples[at])) &&
           samples[at].t_s - r.t_s <= 2 * period)
      ++at;
    if (at >= samples.size() || samples[at].t_s - r.t_s > 2 * period) {
      ++left_out;
      continue;
    }
    std::copy_n(value, width, first_of(samples[at]));
  }
  return left_out;
}

void sort_by_time(std::vector<Sample>& samples) {
  std::stable_sort(samples.begin(), samples.end(),
                   [](const Sample& a, const Sample& b) { return a.t_s < b.t_s; });
}

}  // namespace

Result<LogRecording> read_log_recording(const std::string& path, const LogTopics& topics,
                                        const std::string& option_prefix) {
  auto listing = list_log(path);
  if (!listing) return listing.error();
  auto gyro_topic = topic_for(*listing, topics.gyro, LogGroup::kGyro, false, path, option_prefix);
  if (!gyro_topic) return gyro_topic.error();
  auto gyro = read_log_topic(path, *gyro_topic, LogGroup::kGyro);
  if (!gyro) return gyro.error();
  if (!gyro->content.gyro)
    return bad_input(fmt::format("{}: topic {} has no gyro readings", path, *gyro_topic));
  LogRecording out;
  out.samples = std::move(gyro->samples);
  sort_by_time(out.samples);
  out.topics.push_back(gyro->topic);
  out.notes = gyro->notes;
  auto add_group = [&](LogGroup group, const std::string& named, bool in_primary) -> Status {
    if (in_primary || named == "none") return ok_status();
    auto topic = topic_for(*listing, named, group, true, path, option_prefix);
    // A temperature is a help, not a need: several topics with one (PX4 logs one with each
    // sensor) and none named read none.
    if (!topic && group == LogGroup::kTemp) {
      out.notes.push_back(topic.error().message + " (no temperature read)");
      return ok_status();
    }
    if (!topic) return topic.error();
    if (topic->empty() || *topic == *gyro_topic) return ok_status();
    auto read = read_log_topic(path, *topic, group);
    if (!read) return read.error();
    sort_by_time(read->samples);
    out.topics.push_back(read->topic);
    for (const std::string& note : read->notes) out.notes.push_back(note);
    if (const size_t left = place_readings(out.samples, read->samples, group); left > 0)
      out.notes.push_back(
          fmt::format("{} of {}'s readings have no gyro sample within two "
                      "periods after them: left out",
                      left, read->topic));
    return ok_status();
  };
  GYROCAL_TRY(add_group(LogGroup::kAccel, topics.accel, gyro->content.accel));
  GYROCAL_TRY(add_group(LogGroup::kMag, topics.mag, gyro->content.mag));
  GYROCAL_TRY(add_group(LogGroup::kTemp, topics.temp, gyro->content.temp));
  for (const Sample& s : out.samples) {
    out.channels.accel = out.channels.accel || has_reading(s.accel_g);
    out.channels.mag = out.channels.mag || has_reading(s.mag);
    out.channels.temp = out.channels.temp || has_reading(s.temp_c);
  }
  if (out.samples.size() < 2)
    return bad_input(fmt::format("{}: topic {} has {} readings; a recording needs two at least",
                                 path, *gyro_topic, out.samples.size()));
  return out;
}

}  // namespace gyrocal
