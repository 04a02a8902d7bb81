#include "io/logs/mcap.hpp"

#include <fmt/format.h>
#include <zlib.h>

#include <map>
#include <optional>

#include "io/files/atomic_file.hpp"
#include "io/logs/chunk_compression.hpp"
#include "io/logs/little_endian.hpp"

namespace gyrocal {

namespace {

constexpr std::string_view kMagic("\x89MCAP0\r\n", 8);
constexpr uint8_t kSchema = 0x03, kChannel = 0x04, kMessage = 0x05, kChunk = 0x06, kDataEnd = 0x0F;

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

  // The records of `region` (the file after its magic, or a chunk's records, `base` bytes into
  // the file); an error for a chunk that does not decompress or whose CRC is not its records'.
  Status records(std::string_view region, bool in_chunk, uint64_t base) {
    size_t pos = 0;
    while (pos < region.size()) {
      if (!in_chunk && region.substr(pos) == kMagic) return ok_status();  // the closing magic
      if (region.size() - pos < 9) {
        cut(in_chunk, base + pos);
        return ok_status();
      }
      const auto op = static_cast<uint8_t>(region[pos]);
      Fields head(region.substr(pos + 1, 8));
      const uint64_t length = head.integer(8);
      if (length > region.size() - pos - 9) {
        cut(in_chunk, base + pos);
        return ok_status();
      }
      const std::string_view body = region.substr(pos + 9, length);
      const uint64_t at = base + pos;
      pos += 9 + length;
      if (op == kDataEnd && !in_chunk) {
        ended_ = true;
        continue;  // the summary after it repeats the schemas and channels
      }
      if (op == kSchema) schema(body);
      if (op == kChannel) channel(body);
      if (op == kMessage && !ended_) message(body);
      if (op == kChunk && !in_chunk && !ended_) GYROCAL_TRY(chunk(body, at));
    }
    // The whole records end where the file does, with no data end: its writing stopped there.
    if (!in_chunk && !ended_) unended_at_ = base + pos;
    return ok_status();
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
  // A record that runs past its region: damaged inside a chunk, the recording's end outside.
  void cut(bool in_chunk, uint64_t at) {
    if (in_chunk)
      ++damaged_;
    else
      cut_at_ = at;
  }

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

  Status chunk(std::string_view body, uint64_t at) {
    Fields f(body);
    (void)f.integer(8);  // start time
    (void)f.integer(8);  // end time
    const uint64_t size = f.integer(8);
    const auto crc = static_cast<uint32_t>(f.integer(4));
    const std::string_view compression = f.prefixed(4);
    const std::string_view records_data = f.prefixed(8);
    if (!f.ok())
      return bad_input(
          fmt::format("{}: the chunk at byte {}: its fields run past its length", path_, at));
    const std::optional<ChunkCompression> method = compression_named(compression);
    if (!method)
      return bad_input(
          fmt::format("{}: the chunk at byte {} is compressed as '{}' (MCAP's are "
                      "zstd, lz4 or none)",
                      path_, at, compression));
    auto inner = decompress_chunk(*method, records_data, size);
    if (!inner)
      return bad_input(
          fmt::format("{}: the chunk at byte {}: {}", path_, at, inner.error().message));
    // A CRC of 0: none computed (the specification's).
    if (crc != 0 && check_crc_) {
      const auto actual = static_cast<uint32_t>(crc32(
          0, reinterpret_cast<const Bytef*>(inner->data()), static_cast<uInt>(inner->size())));
      if (actual != crc)
        return bad_input(
            fmt::format("{}: the chunk at byte {}: its records' CRC is {:08x}, the "
                        "chunk says {:08x} (the file is damaged)",
                        path_, at, actual, crc));
    }
    return records(*inner, true, at);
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
  bool ended_ = false;
};

}  // namespace

bool is_mcap(std::string_view head) {
  return head.substr(0, kMagic.size()) == kMagic;
}

Result<Mcap> Mcap::read(const std::string& path) {
  auto bytes = read_file(path);
  if (!bytes) return bytes.error();
  return parse(std::move(*bytes), path);
}

Result<Mcap> Mcap::parse(std::string bytes, const std::string& path) {
  if (!is_mcap(bytes)) return bad_input(path + ": not an MCAP file (no MCAP magic)");
  Mcap mcap;
  mcap.bytes_ = std::move(bytes);
  mcap.path_ = path;
  const Scanner::Visit none;
  Scanner scanner(path, none);
  GYROCAL_TRY(
      scanner.records(std::string_view(mcap.bytes_).substr(kMagic.size()), false, kMagic.size()));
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
  Scanner scanner(path_, filtered, /*check_crc=*/false);  // parse checked them
  return scanner.records(std::string_view(bytes_).substr(kMagic.size()), false, kMagic.size());
}

}  // namespace gyrocal
