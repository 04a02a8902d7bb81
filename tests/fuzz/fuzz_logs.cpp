// The logs other tools write (io/logs/): a ULog's bytes, parsed, listed and read as every
// IMU topic's samples.
#include <map>

#include "io/logs/log_file.hpp"
#include "io/logs/mcap.hpp"
#include "io/logs/ros1_bag.hpp"
#include "io/logs/ulog.hpp"
#include "io/logs/ulog_imu.hpp"
#include "tests/fuzz/fuzz_targets.hpp"

namespace gyrocal::fuzz {

int ulog(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  auto log = ULog::parse(bytes, "fuzz.ulg");
  if (!log) return 0;
  for (const ULogTopic& topic : log->topics()) {
    const ULogFormat& format = log->format_of(topic);
    FUZZ_CHECK(format.data_size <= format.size);
    for (uint64_t at : topic.messages) {
      // Every message kept holds its format's data, inside the file.
      FUZZ_CHECK(at + format.data_size <= size);
      const std::string_view payload = log->payload(at, format);
      FUZZ_CHECK(payload.size() >= format.data_size);
      for (const ULogField& field : format.fields)
        for (size_t i = 0; i < field.count && i < 4; ++i) (void)ULog::number(payload, field, i);
    }
    if (imu_content(*log, topic).any()) {
      size_t visited = 0;
      auto read = visit_ulog_topic(*log, topic, "fuzz.ulg", [&](const Sample&) { ++visited; });
      if (read) FUZZ_CHECK(visited <= topic.messages.size());
    }
  }
  const std::string path = scratch_file("log.ulg", bytes);
  auto listing = list_log(path);
  FUZZ_CHECK(listing.ok());
  FUZZ_CHECK(listing->topics.size() == log->topics().size());
  (void)read_log_topic(path, "", LogGroup::kGyro);
  return 0;
}

// A ROS 1 bag's bytes: parsed, listed and read as every topic's samples (each decoded as an IMU
// topic, whatever its type says).
int ros1_bag(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  auto bag = Ros1Bag::parse(bytes, "fuzz.bag");
  if (!bag) return 0;
  // A second pass over one topic visits the messages the first one counted for it.
  std::map<std::string, size_t> counted;
  for (const BagConnection& c : bag->connections()) counted[c.topic] += c.count;
  for (const auto& [topic, count] : counted) {
    size_t seen = 0;
    FUZZ_CHECK(bag->for_each(topic, [&](uint64_t, std::string_view) { ++seen; }).ok());
    FUZZ_CHECK(seen == count);
  }
  const std::string path = scratch_file("log.bag", bytes);
  auto listing = list_log(path);
  FUZZ_CHECK(listing.ok());
  for (const LogTopicInfo& t : listing->topics)
    for (LogGroup g : {LogGroup::kGyro, LogGroup::kMag}) (void)read_log_topic(path, t.label, g);
  return 0;
}

// An MCAP file's bytes: parsed, read from memory and from a file alike, listed and read as
// every topic's samples.
int mcap(const uint8_t* data, size_t size) {
  const std::string bytes(reinterpret_cast<const char*>(data), size);
  // From the summary, whatever it claims: reading the records ends in messages or an error.
  if (auto summary = Mcap::parse(bytes, "fuzz.mcap", McapIndex::kSummary); summary.ok())
    for (const McapChannel& c : summary->channels())
      (void)summary->for_each(c.topic, [](uint64_t, std::string_view) {});
  auto file = Mcap::parse(bytes, "fuzz.mcap");
  if (!file) return 0;
  std::map<std::string, size_t> counted;
  for (const McapChannel& c : file->channels()) counted[c.topic] += c.count;
  for (const auto& [topic, count] : counted) {
    size_t seen = 0;
    FUZZ_CHECK(file->for_each(topic, [&](uint64_t, std::string_view) { ++seen; }).ok());
    FUZZ_CHECK(seen == count);
  }
  const std::string path = scratch_file("log.mcap", bytes);
  // Read from the file where its records are (io/files/file_window.hpp): what memory gives.
  auto from_file = Mcap::read(path);
  FUZZ_CHECK(from_file.ok() && from_file->channels().size() == file->channels().size());
  for (const auto& [topic, count] : counted) {
    size_t seen = 0;
    FUZZ_CHECK(from_file->for_each(topic, [&](uint64_t, std::string_view) { ++seen; }).ok());
    FUZZ_CHECK(seen == count);
  }
  auto listing = list_log(path);
  FUZZ_CHECK(listing.ok());
  for (const LogTopicInfo& t : listing->topics)
    for (LogGroup g : {LogGroup::kGyro, LogGroup::kMag}) (void)read_log_topic(path, t.label, g);
  return 0;
}

}  // namespace gyrocal::fuzz
