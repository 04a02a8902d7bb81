#include "io/logs/mcap_writer.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>
#include <zlib.h>
#include <zstd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "core/base/units.hpp"
#include "io/files/atomic_file.hpp"
#include "io/logs/ros_messages.hpp"

namespace gyrocal {

namespace {

constexpr std::string_view kMagic("\x89MCAP0\r\n", 8);
constexpr uint8_t kHeader = 0x01, kFooter = 0x02, kSchema = 0x03, kChannel = 0x04, kMessage = 0x05,
                  kChunk = 0x06, kMessageIndex = 0x07, kChunkIndex = 0x08, kStatistics = 0x0B,
                  kSummaryOffset = 0x0E, kDataEnd = 0x0F;
constexpr uint16_t kImuChannel = 1, kMagChannel = 2, kTemperatureChannel = 3;
// A chunk ends at this many bytes of records or this much log time, whichever comes first: a
// recording cut off loses at most the last second.
constexpr size_t kChunkBytes = 1 << 20;
constexpr uint64_t kChunkNs = 1'000'000'000;
constexpr double kMicroteslaPerTesla = 1e6;

void le(std::string& out, uint64_t v, size_t width) {
  for (size_t i = 0; i < width; ++i) out += static_cast<char>((v >> (8 * i)) & 0xFF);
}
void str(std::string& out, std::string_view s) {
  le(out, s.size(), 4);
  out.append(s);
}
std::string record(uint8_t op, const std::string& body) {
  std::string out(1, static_cast<char>(op));
  le(out, body.size(), 8);
  return out + body;
}
uint32_t crc_of(std::string_view bytes) {
  return static_cast<uint32_t>(
      crc32(0, reinterpret_cast<const Bytef*>(bytes.data()), static_cast<uInt>(bytes.size())));
}

// The ros2msg definitions as ROS 2 stores them: the type's fields, then each type it uses.
constexpr const char* kHeaderDefinitions =
    "================================================================================\n"
    "MSG: std_msgs/Header\n"
    "builtin_interfaces/Time stamp\n"
    "string frame_id\n"
    "================================================================================\n"
    "MSG: builtin_interfaces/Time\n"
    "int32 sec\n"
    "uint32 nanosec\n"
    "================================================================================\n"
    "MSG: geometry_msgs/Quaternion\n"
    "float64 x\n"
    "float64 y\n"
    "float64 z\n"
    "float64 w\n"
    "================================================================================\n"
    "MSG: geometry_msgs/Vector3\n"
    "float64 x\n"
    "float64 y\n"
    "float64 z\n";
const std::string kImuDefinition = std::string(
                                       "std_msgs/Header header\n"
                                       "geometry_msgs/Quaternion orientation\n"
                                       "float64[9] orientation_covariance\n"
                                       "geometry_msgs/Vector3 angular_velocity\n"
                                       "float64[9] angular_velocity_covariance\n"
                                       "geometry_msgs/Vector3 linear_acceleration\n"
                                       "float64[9] linear_acceleration_covariance\n") +
                                   kHeaderDefinitions;
const std::string kMagDefinition = std::string(
                                       "std_msgs/Header header\n"
                                       "geometry_msgs/Vector3 magnetic_field\n"
                                       "float64[9] magnetic_field_covariance\n") +
                                   kHeaderDefinitions;

const std::string kTemperatureDefinition = std::string(
                                               "std_msgs/Header header\n"
                                               "float64 temperature\n"
                                               "float64 variance\n") +
                                           kHeaderDefinitions;

std::string schema_record(uint16_t id, std::string_view name, const std::string& definition) {
  std::string body;
  le(body, id, 2);
  str(body, name);
  str(body, "ros2msg");
  str(body, definition);
  return record(kSchema, body);
}

std::string channel_record(uint16_t id, std::string_view topic) {
  std::string body;
  le(body, id, 2);
  le(body, id, 2);  // each channel has its own schema, of the same id
  str(body, topic);
  str(body, "cdr");
  le(body, 0, 4);  // no metadata
  return record(kChannel, body);
}

// The topics a source's channels are written on, with their schemas.
struct Declared {
  uint16_t id;
  const char* topic;
  const char* type;
  const std::string* definition;
};
std::vector<Declared> declared(const Channels& channels) {
  std::vector<Declared> out = {
      {kImuChannel, kMcapImuTopic, "sensor_msgs/msg/Imu", &kImuDefinition}};
  if (channels.mag)
    out.push_back({kMagChannel, kMcapMagTopic, "sensor_msgs/msg/MagneticField", &kMagDefinition});
  if (channels.temp)
    out.push_back({kTemperatureChannel, kMcapTemperatureTopic, "sensor_msgs/msg/Temperature",
                   &kTemperatureDefinition});
  return out;
}

// The schemas, then the channels: written once before the first chunk and again in the
// summary.
std::string schema_records(const Channels& channels) {
  std::string out;
  for (const Declared& d : declared(channels)) out += schema_record(d.id, d.type, *d.definition);
  return out;
}
std::string channel_records(const Channels& channels) {
  std::string out;
  for (const Declared& d : declared(channels)) out += channel_record(d.id, d.topic);
  return out;
}

}  // namespace

McapSampleWriter::~McapSampleWriter() {
  abandon();
}

Status McapSampleWriter::append(const std::string& bytes) {
  GYROCAL_TRY(write_all(fd_, bytes.data(), bytes.size(), part_path_));
  written_ += bytes.size();
  return ok_status();
}

Status McapSampleWriter::open(const std::string& final_path, const Channels& channels) {
  abandon();
  final_path_ = final_path;
  part_path_ = final_path + ".part";
  channels_ = channels;
  written_ = last_ns_ = first_ns_ = 0;
  sequence_ = 0;
  chunk_.clear();
  chunks_.clear();
  for (int c = 0; c < 4; ++c) {
    chunk_index_[c].clear();
    message_counts_[c] = 0;
  }
  fd_ = ::open(part_path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) return io_error("cannot create " + part_path_ + ": " + std::strerror(errno));
  std::string head(kMagic);
  std::string header;
  str(header, "ros2");
  str(header, "gyrocal " GYROCAL_VERSION);
  head += record(kHeader, header);
  head += schema_records(channels) + channel_records(channels);
  return append(head);
}

void McapSampleWriter::message(uint16_t channel, uint64_t log_ns, const std::string& data) {
  if (chunk_.empty()) chunk_start_ns_ = log_ns;
  chunk_end_ns_ = log_ns;
  chunk_index_[channel].push_back({log_ns, chunk_.size()});
  std::string body;
  le(body, channel, 2);
  le(body, ++sequence_, 4);
  le(body, log_ns, 8);
  le(body, log_ns, 8);  // published when logged
  body += data;
  chunk_ += record(kMessage, body);
  ++message_counts_[channel];
}

Status McapSampleWriter::write(const Sample& s) {
  if (fd_ < 0) return io_error("the MCAP writer is not open");
  if (!(s.t_s >= 0) || !(s.t_s < 1e10))
    return bad_input(fmt::format(
        "{}: a sample at t = {} s cannot be stamped as a ROS time (seconds from 0 to 1e10)",
        final_path_, s.t_s));
  auto log_ns = static_cast<uint64_t>(std::llround(s.t_s * 1e9));
  if (message_counts_[kImuChannel] == 0) first_ns_ = log_ns;
  log_ns = std::max(log_ns, last_ns_);  // time never goes back in a recording
  last_ns_ = log_ns;
  RosImu imu;
  imu.stamp_s = static_cast<double>(log_ns) * 1e-9;
  imu.gyro_rad_s = s.gyro_dps * kRadPerDeg;
  imu.accel_mps2 = channels_.accel ? Eigen::Vector3d(s.accel_g * kMps2PerG)
                                   : Eigen::Vector3d::Constant(kNoReading);
  message(kImuChannel, log_ns, ros2_imu_bytes(imu, "imu"));
  if (channels_.mag && has_reading(s.mag)) {
    RosMagneticField field;
    field.stamp_s = imu.stamp_s;
    field.field_t = s.mag / kMicroteslaPerTesla;
    message(kMagChannel, log_ns, ros2_magnetic_field_bytes(field, "imu"));
  }
  if (channels_.temp && has_reading(s.temp_c)) {
    RosTemperature temperature;
    temperature.stamp_s = imu.stamp_s;
    temperature.temperature_c = s.temp_c;
    message(kTemperatureChannel, log_ns, ros2_temperature_bytes(temperature, "imu"));
  }
  if (chunk_.size() >= kChunkBytes || chunk_end_ns_ - chunk_start_ns_ >= kChunkNs)
    return end_chunk();
  return ok_status();
}

// The chunk in hand, compressed with zstd, then each channel's message index.
Status McapSampleWriter::end_chunk() {
  if (chunk_.empty()) return ok_status();
  std::string compressed(ZSTD_compressBound(chunk_.size()), '\0');
  const size_t n =
      ZSTD_compress(compressed.data(), compressed.size(), chunk_.data(), chunk_.size(), 3);
  if (ZSTD_isError(n))
    return io_error(
        fmt::format("{}: zstd cannot compress a chunk: {}", part_path_, ZSTD_getErrorName(n)));
  compressed.resize(n);
  std::string body;
  le(body, chunk_start_ns_, 8);
  le(body, chunk_end_ns_, 8);
  le(body, chunk_.size(), 8);
  le(body, crc_of(chunk_), 4);
  str(body, "zstd");
  le(body, compressed.size(), 8);
  body += compressed;
  ChunkIndex index{.start_ns = chunk_start_ns_,
                   .end_ns = chunk_end_ns_,
                   .offset = written_,
                   .length = 9 + body.size(),
                   .uncompressed = chunk_.size(),
                   .compressed = compressed.size(),
                   .message_index_offsets = {},
                   .message_index_length = 0};
  std::string bytes = record(kChunk, body);
  for (uint16_t c : {kImuChannel, kMagChannel, kTemperatureChannel}) {
    if (chunk_index_[c].empty()) continue;
    std::string entries;
    for (const IndexEntry& e : chunk_index_[c]) {
      le(entries, e.log_ns, 8);
      le(entries, e.offset, 8);
    }
    std::string index_body;
    le(index_body, c, 2);
    le(index_body, entries.size(), 4);
    index_body += entries;
    index.message_index_offsets.emplace_back(c, written_ + bytes.size());
    bytes += record(kMessageIndex, index_body);
    chunk_index_[c].clear();
  }
  index.message_index_length = bytes.size() - index.length;
  chunk_.clear();
  chunks_.push_back(std::move(index));
  return append(bytes);
}

Status McapSampleWriter::commit() {
  if (fd_ < 0) return io_error("the MCAP writer is not open");
  Status closed = end_chunk();
  std::string tail;
  std::string data_end;
  le(data_end, 0, 4);  // no data section CRC
  tail += record(kDataEnd, data_end);
  // The summary: the declarations, the statistics and the chunk indexes, each group found
  // from the summary offsets after it.
  const uint64_t summary_start = written_ + tail.size();
  std::string summary;
  std::vector<std::tuple<uint8_t, uint64_t, uint64_t>> groups;
  auto group = [&](uint8_t op, const std::string& bytes) {
    groups.emplace_back(op, summary_start + summary.size(), bytes.size());
    summary += bytes;
  };
  group(kSchema, schema_records(channels_));
  group(kChannel, channel_records(channels_));
  std::string stats;
  const std::vector<Declared> channels = declared(channels_);
  const auto channel_count = static_cast<uint16_t>(channels.size());
  uint64_t total = 0;
  for (const Declared& d : channels) total += message_counts_[d.id];
  le(stats, total, 8);
  le(stats, channel_count, 2);  // schemas
  le(stats, channel_count, 4);  // channels
  le(stats, 0, 4);              // attachments
  le(stats, 0, 4);              // metadata
  le(stats, chunks_.size(), 4);
  le(stats, first_ns_, 8);
  le(stats, last_ns_, 8);
  std::string counts;
  for (const Declared& d : channels) {
    le(counts, d.id, 2);
    le(counts, message_counts_[d.id], 8);
  }
  le(stats, counts.size(), 4);
  stats += counts;
  group(kStatistics, record(kStatistics, stats));
  std::string chunk_indexes;
  for (const ChunkIndex& c : chunks_) {
    std::string body;
    le(body, c.start_ns, 8);
    le(body, c.end_ns, 8);
    le(body, c.offset, 8);
    le(body, c.length, 8);
    std::string offsets;
    for (const auto& [channel, at] : c.message_index_offsets) {
      le(offsets, channel, 2);
      le(offsets, at, 8);
    }
    le(body, offsets.size(), 4);
    body += offsets;
    le(body, c.message_index_length, 8);
    str(body, "zstd");
    le(body, c.compressed, 8);
    le(body, c.uncompressed, 8);
    chunk_indexes += record(kChunkIndex, body);
  }
  if (!chunks_.empty()) group(kChunkIndex, chunk_indexes);
  const uint64_t offsets_start = summary_start + summary.size();
  for (const auto& [op, start, length] : groups) {
    std::string body(1, static_cast<char>(op));
    le(body, start, 8);
    le(body, length, 8);
    summary += record(kSummaryOffset, body);
  }
  // The footer: where the summary and its offsets start, and a CRC of the summary through
  // those two fields.
  std::string footer_record(1, static_cast<char>(kFooter));
  le(footer_record, 8 + 8 + 4, 8);
  le(footer_record, summary_start, 8);
  le(footer_record, offsets_start, 8);
  le(footer_record, crc_of(summary + footer_record), 4);
  tail += summary + footer_record + std::string(kMagic);
  if (closed) closed = append(tail);
  if (closed && ::fsync(fd_) != 0)
    closed = io_error("cannot flush " + part_path_ + ": " + std::strerror(errno));
  if (closed && ::close(fd_) != 0)
    closed = io_error("cannot flush " + part_path_ + ": " + std::strerror(errno));
  else if (!closed)
    ::close(fd_);
  fd_ = -1;
  if (!closed) {
    std::remove(part_path_.c_str());
    return closed;
  }
  return commit_file(part_path_, final_path_);
}

void McapSampleWriter::abandon() {
  if (fd_ < 0) return;
  ::close(fd_);
  fd_ = -1;
  std::remove(part_path_.c_str());
}

}  // namespace gyrocal
