#include "io/logs/mcap.hpp"

#include <fmt/format.h>
#include <zlib.h>

#include <map>
#include <optional>

#include "io/logs/chunk_compression.hpp"
#include "io/logs/chunk_pipeline.hpp"
#include "io/logs/little_endian.hpp"

namespace gyrocal {

namespace {

constexpr std::string_view kMagic("\x89MCAP0\r\n", 8);
constexpr uint8_t kFooter = 0x02, kSchema = 0x03, kChannel = 0x04, kMessage = 0x05, kChunk = 0x06,
                  kStatistics = 0x0B, kDataEnd = 0x0F;

// Reads a record's fields in order; once past its end, every read fails.
class Fields {
 public:
  explicit Fields(std::string_view data) : data_(data) {}
  bool ok() const { return ok_; }
  uint64_t integer(size_t width) {
    if (!ok_ || width > data_.size() - pos_) return fail();
    const uint64_t v = little_endian(data_, pos_, width);
    pos_ += width;
    return v;
  }
  // A string or byte array with a length prefix of `width` bytes.
  std::string_view prefixed(size_t width) {
    const uint64_t n = integer(width);
    if (!ok_ || n > data_.size() - pos_) {
      fail();
      return {};
    }
    const std::string_view out = data_.substr(pos_, n);
    pos_ += n;
    return out;
  }
  std::string_view rest() {
    const std::string_view out = ok_ ? data_.substr(pos_) : std::string_view();
    pos_ = data_.size();
    return out;
  }

 private:
  uint64_t fail() {
    ok_ = false;
    return 0;
  }
  std::string_view data_;
  size_t pos_ = 0;
  bool ok_ = true;
};

std::optional<ChunkCompression> compression_named(std::string_view name) {
  if (name.empty()) return ChunkCompression::kNone;
  if (name == "zstd") return ChunkCompression::kZstd;
  if (name == "lz4") return ChunkCompression::kLz4;
  return std::nullopt;
}

struct Schema {
  std::string name;
};

class Scanner {
 public:
  using Visit = std::function<void(const McapChannel&, uint64_t, std::string_view)>;
  // `check_crc`: the chunks' CRCs are checked (a second pass over bytes a first pass checked
  // need not check them again).
  Scanner(const std::string& path, const Visit& visit, bool check_crc = true)
      : path_(path), visit_(visit), check_crc_(check_crc) {}

  // The file's records after its magic, in order; its chunks read and decompressed ahead on
  // other threads (chunk_pipeline.hpp). Two walks over the records' headers: the first lists
  // the chunks for the pipeline (and finds where the file ends), the second reads every record
  // as it stands, each chunk's from the pipeline. An error for a chunk that does not decompress
  // or whose CRC is not its records', or a file that cannot be read.
  Status file_records(FileWindow& file) {
    std::vector<PipelinedChunk> chunks;
    GYROCAL_TRY(walk(file, [&](uint8_t op, uint64_t at, uint64_t length) -> Status {
      if (op != kChunk) return ok_status();
      auto fields = chunk_fields(file, at, length);
      if (!fields) return fields.error();
      chunks.push_back({fields->compression, fields->records_at, fields->stored, fields->size,
                        fields->crc != 0 && check_crc_});
      return ok_status();
    }));
    ChunkPipeline pipeline(file, std::move(chunks));
    return walk(file, [&](uint8_t op, uint64_t at, uint64_t length) -> Status {
      if (op != kChunk) {
        auto body = file.at(at + 9, length);
        if (!body) return body.error();
        record(op, *body);
        return ok_status();
      }
      auto inner = pipeline.next();
      if (!inner)
        return bad_input(
            fmt::format("{}: the chunk at byte {}: {}", path_, at, inner.error().message));
      // A CRC of 0: none computed (the specification's). The first walk checked the fields.
      auto fields = chunk_fields(file, at, length);
      if (!fields) return fields.error();
      if (fields->crc != 0 && check_crc_ && inner->crc != fields->crc)
        return bad_input(
            fmt::format("{}: the chunk at byte {}: its records' CRC is {:08x}, the "
                        "chunk says {:08x} (the file is damaged)",
                        path_, at, inner->crc, fields->crc));
      chunk_records(inner->records);
      return ok_status();
    });
  }

  // A schema, a channel or a message, wherever it stands.
  void record(uint8_t op, std::string_view body) {
    if (op == kSchema) schema(body);
    if (op == kChannel) channel(body);
    if (op == kMessage) message(body);
  }

  std::map<uint16_t, McapChannel>& channels() { return channels_; }
  std::vector<std::string> notes() const {
    std::vector<std::string> out = notes_;
    if (damaged_ > 0) out.push_back(fmt::format("{} records not readable, left out", damaged_));
    if (orphans_ > 0)
      out.push_back(fmt::format("{} messages of no channel the file declares", orphans_));
    if (unended_at_ && !cut_at_)
      out.push_back(fmt::format(
          "the file ends at byte {} after a whole record, with no data end nor footer (a "
          "recording cut off): read as far as it goes",
          *unended_at_));
    if (cut_at_)
      out.push_back(
          fmt::format("the file ends mid-record at byte {} (a recording cut off): read "
                      "as far as it goes",
                      *cut_at_));
    return out;
  }

 private:
  void schema(std::string_view body) {
    Fields f(body);
    const auto id = static_cast<uint16_t>(f.integer(2));
    const std::string_view name = f.prefixed(4);
    if (!f.ok()) return void(++damaged_);
    schemas_.try_emplace(id, Schema{std::string(name)});
  }

  void channel(std::string_view body) {
    Fields f(body);
    McapChannel c;
    c.id = static_cast<uint16_t>(f.integer(2));
    const auto schema_id = static_cast<uint16_t>(f.integer(2));
    c.topic = std::string(f.prefixed(4));
    c.message_encoding = std::string(f.prefixed(4));
    if (!f.ok()) return void(++damaged_);
    if (const auto s = schemas_.find(schema_id); s != schemas_.end()) c.type = s->second.name;
    const auto known = channels_.find(c.id);
    if (known == channels_.end()) {
      channels_.emplace(c.id, std::move(c));
    } else if (known->second.type.empty()) {
      known->second.type = c.type;
    }
  }

  void message(std::string_view body) {
    Fields f(body);
    const auto id = static_cast<uint16_t>(f.integer(2));
    (void)f.integer(4);  // sequence
    const uint64_t log_ns = f.integer(8);
    (void)f.integer(8);  // publish time
    const std::string_view data = f.rest();
    const auto c = channels_.find(id);
    if (!f.ok() || c == channels_.end()) return void(++orphans_);
    McapChannel& channel = c->second;
    if (channel.count == 0) channel.first_ns = log_ns;
    channel.last_ns = log_ns;
    ++channel.count;
    if (visit_) visit_(channel, log_ns, data);
  }

  // The file's top-level records in order after its magic, each schema, channel, message and
  // chunk handed to `visit` with its offset and its body's length (after the data end, only the
  // schemas and channels the summary repeats); where the file ends cut off, or with no data
  // end, noted.
  template <class Visit>
  Status walk(FileWindow& file, Visit&& visit) {
    const uint64_t size = file.size();
    uint64_t pos = kMagic.size();
    bool ended = false;
    while (pos < size) {
      if (size - pos == kMagic.size()) {
        auto tail = file.at(pos, kMagic.size());
        if (!tail) return tail.error();
        if (*tail == kMagic) return ok_status();  // the closing magic
      }
      if (size - pos < 9) {
        cut_at_ = pos;  // a record that runs past the file: the recording's end
        return ok_status();
      }
      auto header = file.at(pos, 9);
      if (!header) return header.error();
      const auto op = static_cast<uint8_t>((*header)[0]);
      const uint64_t length = little_endian(*header, 1, 8);
      if (length > size - pos - 9) {
        cut_at_ = pos;
        return ok_status();
      }
      const uint64_t at = pos;
      pos += 9 + length;
      if (op == kDataEnd) ended = true;  // the summary after it repeats the schemas and channels
      if (op == kSchema || op == kChannel || (!ended && (op == kMessage || op == kChunk)))
        GYROCAL_TRY(visit(op, at, length));
    }
    // The whole records end where the file does, with no data end: its writing stopped there.
    if (!ended) unended_at_ = pos;
    return ok_status();
  }

  struct ChunkFields {
    uint64_t size = 0;
    uint32_t crc = 0;
    ChunkCompression compression = ChunkCompression::kNone;
    uint64_t records_at = 0, stored = 0;  // where its records are in the file, as stored
  };

  // The fields of the chunk record at `at` (its body `length` bytes) before its records.
  Result<ChunkFields> chunk_fields(FileWindow& file, uint64_t at, uint64_t length) const {
    const auto past = [&] {
      return bad_input(
          fmt::format("{}: the chunk at byte {}: its fields run past its length", path_, at));
    };
    // Start and end times, the records' size and CRC, the compression's name and its length.
    constexpr uint64_t kFixed = 8 + 8 + 8 + 4 + 4;
    if (length < kFixed) return past();
    auto head = file.at(at + 9, kFixed);
    if (!head) return head.error();
    ChunkFields out;
    out.size = little_endian(*head, 16, 8);
    out.crc = static_cast<uint32_t>(little_endian(*head, 24, 4));
    const uint64_t name_length = little_endian(*head, 28, 4);
    if (name_length > length - kFixed || length - kFixed - name_length < 8) return past();
    auto named = file.at(at + 9 + kFixed, name_length + 8);
    if (!named) return named.error();
    const std::string_view compression = named->substr(0, name_length);
    out.stored = little_endian(*named, name_length, 8);
    out.records_at = at + 9 + kFixed + name_length + 8;
    if (out.stored > length - kFixed - name_length - 8) return past();
    const std::optional<ChunkCompression> method = compression_named(compression);
    if (!method)
      return bad_input(
          fmt::format("{}: the chunk at byte {} is compressed as '{}' (MCAP's are "
                      "zstd, lz4 or none)",
                      path_, at, compression));
    out.compression = *method;
    return out;
  }

  // A chunk's records: a record that runs past the chunk is damaged.
  void chunk_records(std::string_view region) {
    size_t pos = 0;
    while (pos < region.size()) {
      if (region.size() - pos < 9) return void(++damaged_);
      const auto op = static_cast<uint8_t>(region[pos]);
      const uint64_t length = little_endian(region, pos + 1, 8);
      if (length > region.size() - pos - 9) return void(++damaged_);
      if (op != kChunk && op != kDataEnd) record(op, region.substr(pos + 9, length));
      pos += 9 + length;
    }
  }

  const std::string& path_;
  const Visit& visit_;
  bool check_crc_;
  std::map<uint16_t, Schema> schemas_;
  std::map<uint16_t, McapChannel> channels_;
  std::vector<std::string> notes_;
  uint64_t damaged_ = 0, orphans_ = 0;
  std::optional<uint64_t> cut_at_;      // where the last whole record ends, when the file is cut
  std::optional<uint64_t> unended_at_;  // the file's end, when no data end came before it
};

// The channels as the summary section holds them (mcap.dev/spec#summary-section), with their
// counts from its statistics: where the writer closed the file, what it holds without a pass
// through its chunks. None where there is no footer, no summary, no statistics, or the
// summary's CRC is not its bytes'.
std::optional<std::vector<McapChannel>> summary_channels(FileWindow& file) {
  constexpr size_t kFooterBytes = 9 + 20;
  const uint64_t size = file.size();
  if (size < 2 * kMagic.size() + kFooterBytes) return std::nullopt;
  const uint64_t footer = size - kMagic.size() - kFooterBytes;
  auto tail = file.at(footer, kFooterBytes + kMagic.size());
  if (!tail || tail->substr(kFooterBytes) != kMagic) return std::nullopt;
  if (static_cast<uint8_t>((*tail)[0]) != kFooter || little_endian(*tail, 1, 8) != 20)
    return std::nullopt;
  const uint64_t start = little_endian(*tail, 9, 8);
  const uint64_t offsets = little_endian(*tail, 17, 8);
  const auto crc = static_cast<uint32_t>(little_endian(*tail, 25, 4));
  if (start < kMagic.size() || start >= footer) return std::nullopt;
  // Every byte from the summary's start through the footer's summary offset field.
  auto covered = file.at(start, footer + 25 - start);
  if (!covered) return std::nullopt;
  if (crc != 0 &&
      crc32_z(0, reinterpret_cast<const Bytef*>(covered->data()), covered->size()) != crc)
    return std::nullopt;
  // Offsets from here on are into `all`, which starts at the summary.
  const std::string_view all = *covered;
  const uint64_t end = (offsets > start && offsets <= footer ? offsets : footer) - start;
  const Scanner::Visit none;
  Scanner scanner(file.path(), none);
  std::optional<std::map<uint16_t, uint64_t>> counts;
  for (uint64_t pos = 0; pos < end;) {
    if (end - pos < 9) return std::nullopt;
    const auto op = static_cast<uint8_t>(all[pos]);
    const uint64_t length = little_endian(all, pos + 1, 8);
    if (length > end - pos - 9) return std::nullopt;
    const std::string_view body = all.substr(pos + 9, length);
    pos += 9 + length;
    if (op == kSchema || op == kChannel) scanner.record(op, body);
    if (op != kStatistics) continue;
    Fields f(body);
    (void)f.integer(8);  // messages
    (void)f.integer(2);  // schemas
    (void)f.integer(4);  // channels
    (void)f.integer(4);  // attachments
    (void)f.integer(4);  // metadata
    (void)f.integer(4);  // chunks
    (void)f.integer(8);  // first message time
    (void)f.integer(8);  // last message time
    const std::string_view map = f.prefixed(4);
    if (!f.ok() || map.size() % 10 != 0) return std::nullopt;
    counts.emplace();
    for (size_t at = 0; at < map.size(); at += 10)
      (*counts)[static_cast<uint16_t>(little_endian(map, at, 2))] = little_endian(map, at + 2, 8);
  }
  if (!counts || scanner.channels().empty() || !scanner.notes().empty()) return std::nullopt;
  std::vector<McapChannel> out;
  for (auto& [id, c] : scanner.channels()) {
    const auto n = counts->find(id);
    c.count = n == counts->end() ? 0 : n->second;
    out.push_back(std::move(c));
  }
  return out;
}

}  // namespace

bool is_mcap(std::string_view head) {
  return head.substr(0, kMagic.size()) == kMagic;
}

Result<Mcap> Mcap::read(const std::string& path, McapIndex index) {
  auto file = FileWindow::open(path);
  if (!file) return file.error();
  return from(std::move(*file), index);
}

Result<Mcap> Mcap::parse(std::string bytes, const std::string& path, McapIndex index) {
  return from(FileWindow(std::move(bytes), path), index);
}

Result<Mcap> Mcap::from(FileWindow file, McapIndex index) {
  auto head = file.at(0, std::min<uint64_t>(file.size(), kMagic.size()));
  if (!head) return head.error();
  if (!is_mcap(*head)) return bad_input(file.path() + ": not an MCAP file (no MCAP magic)");
  Mcap mcap;
  mcap.file_ = std::move(file);
  if (index == McapIndex::kSummary) {
    if (auto channels = summary_channels(mcap.file_)) {
      mcap.channels_ = std::move(*channels);
      mcap.unread_ = true;
      return mcap;
    }
  }
  const Scanner::Visit none;
  Scanner scanner(mcap.file_.path(), none);
  GYROCAL_TRY(scanner.file_records(mcap.file_));
  for (auto& [id, c] : scanner.channels()) mcap.channels_.push_back(std::move(c));
  mcap.notes_ = scanner.notes();
  return mcap;
}

Status Mcap::for_each(
    const std::string& topic,
    const std::function<void(uint64_t log_ns, std::string_view data)>& visit) const {
  const Scanner::Visit filtered = [&](const McapChannel& c, uint64_t ns, std::string_view data) {
    if (c.topic == topic) visit(ns, data);
  };
  // The chunks' CRCs are checked once: by the parse that read them, else here.
  Scanner scanner(file_.path(), filtered, /*check_crc=*/unread_);
  GYROCAL_TRY(scanner.file_records(file_));
  if (unread_) notes_ = scanner.notes();
  return ok_status();
}

}  // namespace gyrocal
