#include "io/logs/ros1_bag.hpp"

#include <fmt/format.h>

#include <map>
#include <optional>

#include "io/files/atomic_file.hpp"
#include "io/logs/chunk_compression.hpp"
#include "io/logs/little_endian.hpp"

namespace gyrocal {

namespace {

constexpr std::string_view kMagic = "#ROSBAG V2.0\n";
constexpr uint8_t kMessageData = 0x02, kChunk = 0x05, kConnection = 0x07;

std::optional<ChunkCompression> compression_named(std::string_view name) {
  if (name == "none") return ChunkCompression::kNone;
  if (name == "bz2") return ChunkCompression::kBz2;
  if (name == "lz4") return ChunkCompression::kLz4;
  return std::nullopt;
}

// A record's header: its name=value fields.
struct Fields {
  std::vector<std::pair<std::string_view, std::string_view>> fields;
  std::optional<std::string_view> get(std::string_view name) const {
    for (const auto& [n, v] : fields)
      if (n == name) return v;
    return std::nullopt;
  }
  std::optional<uint64_t> number(std::string_view name, size_t width) const {
    const auto v = get(name);
    if (!v || v->size() < width) return std::nullopt;
    return little_endian(*v, 0, width);
  }
};

std::optional<Fields> parse_fields(std::string_view header) {
  Fields out;
  size_t pos = 0;
  while (pos < header.size()) {
    if (pos + 4 > header.size()) return std::nullopt;
    const uint64_t len = little_endian(header, pos, 4);
    pos += 4;
    if (len > header.size() - pos) return std::nullopt;
    const std::string_view field = header.substr(pos, len);
    pos += len;
    const size_t eq = field.find('=');
    if (eq == std::string_view::npos) return std::nullopt;
    out.fields.emplace_back(field.substr(0, eq), field.substr(eq + 1));
  }
  return out;
}

// Walks the records of a bag (or of a chunk), connections into `conns`, messages to `visit`.
class Scanner {
 public:
  using Visit = std::function<void(const BagConnection&, uint64_t, std::string_view)>;
  Scanner(const std::string& path, const Visit& visit) : path_(path), visit_(visit) {}

  // The records of `region` (`base` bytes into the file); an error for a chunk that does not
  // decompress to what it says.
  Status records(std::string_view region, bool in_chunk, uint64_t base) {
    size_t pos = 0;
    while (pos < region.size()) {
      const uint64_t at = base + pos;
      if (pos + 4 > region.size()) return cut(in_chunk, at);
      const uint64_t header_len = little_endian(region, pos, 4);
      if (header_len > region.size() - pos - 4) return cut(in_chunk, at);
      const std::string_view header = region.substr(pos + 4, header_len);
      pos += 4 + header_len;
      if (pos + 4 > region.size()) return cut(in_chunk, at);
      const uint64_t data_len = little_endian(region, pos, 4);
      if (data_len > region.size() - pos - 4) return cut(in_chunk, at);
      const std::string_view data = region.substr(pos + 4, data_len);
      pos += 4 + data_len;
      const std::optional<Fields> fields = parse_fields(header);
      const std::optional<uint64_t> op = fields ? fields->number("op", 1) : std::nullopt;
      if (!op) {
        ++damaged_;
        continue;
      }
      if (*op == kChunk) {
        if (in_chunk) {
          ++damaged_;
          continue;
        }
        const auto compression = fields->get("compression");
        const auto size = fields->number("size", 4);
        if (!compression || !size) {
          ++damaged_;
          continue;
        }
        const std::optional<ChunkCompression> method = compression_named(*compression);
        if (!method)
          return bad_input(
              fmt::format("{}: the chunk at byte {} is compressed as '{}' (a bag's "
                          "chunks are none, bz2 or lz4)",
                          path_, at, *compression));
        auto inner = decompress_chunk(*method, data, *size, buffer_);
        if (!inner)
          return bad_input(
              fmt::format("{}: the chunk at byte {}: {}", path_, at, inner.error().message));
        GYROCAL_TRY(records(*inner, true, at));
      } else if (*op == kConnection) {
        connection(*fields, data);
      } else if (*op == kMessageData) {
        message(*fields, data);
      }
    }
    return ok_status();
  }

  std::map<uint32_t, BagConnection>& connections() { return conns_; }
  std::vector<std::string> notes() const {
    std::vector<std::string> out = notes_;
    if (damaged_ > 0) out.push_back(fmt::format("{} records not readable, left out", damaged_));
    if (orphans_ > 0)
      out.push_back(fmt::format("{} messages of no connection the bag declares", orphans_));
    if (cut_at_)
      out.push_back(
          fmt::format("the bag ends mid-record at byte {} (a recording cut off): read "
                      "as far as it goes",
                      *cut_at_));
    return out;
  }

 private:
  // A record that runs past its region: damaged inside a chunk, the recording's end outside.
  Status cut(bool in_chunk, uint64_t at) {
    if (in_chunk) {
      ++damaged_;
    } else {
      cut_at_ = at;
    }
    return ok_status();
  }

  void connection(const Fields& fields, std::string_view data) {
    const auto id = fields.number("conn", 4);
    const auto topic = fields.get("topic");
    if (!id || !topic) {
      ++damaged_;
      return;
    }
    if (conns_.count(static_cast<uint32_t>(*id))) return;  // each connection is written twice
    BagConnection c;
    c.id = static_cast<uint32_t>(*id);
    c.topic = std::string(*topic);
    if (const auto inner = parse_fields(data))
      if (const auto type = inner->get("type")) c.type = std::string(*type);
    conns_.emplace(c.id, std::move(c));
  }

  void message(const Fields& fields, std::string_view data) {
    const auto id = fields.number("conn", 4);
    const auto time = fields.number("time", 8);
    const auto c = id ? conns_.find(static_cast<uint32_t>(*id)) : conns_.end();
    if (!time || c == conns_.end()) {
      ++orphans_;
      return;
    }
    const uint64_t ns = (*time & 0xFFFFFFFFu) * 1000000000ull + (*time >> 32);
    BagConnection& conn = c->second;
    if (conn.count == 0) conn.first_ns = ns;
    conn.last_ns = ns;
    ++conn.count;
    if (visit_) visit_(conn, ns, data);
  }

  const std::string& path_;
  const Visit& visit_;
  std::map<uint32_t, BagConnection> conns_;
  std::vector<std::string> notes_;
  ChunkBuffer buffer_;  // each chunk's records, read before the next is decompressed
  uint64_t damaged_ = 0, orphans_ = 0;
  std::optional<uint64_t> cut_at_;  // where the last whole record ends, when the bag is cut
};

}  // namespace

bool is_ros1_bag(std::string_view head) {
  return head.substr(0, kMagic.size()) == kMagic;
}

const BagConnection* Ros1Bag::connection(std::string_view topic) const {
  for (const BagConnection& c : connections_)
    if (c.topic == topic) return &c;
  return nullptr;
}

Result<Ros1Bag> Ros1Bag::read(const std::string& path) {
  auto bytes = read_file(path);
  if (!bytes) return bytes.error();
  return parse(std::move(*bytes), path);
}

Result<Ros1Bag> Ros1Bag::parse(std::string bytes, const std::string& path) {
  if (!is_ros1_bag(bytes))
    return bad_input(path +
                     ": not a ROS 1 bag (no '#ROSBAG V2.0' line; a 1.2 bag: rosbag "
                     "fix it first)");
  Ros1Bag bag;
  bag.bytes_ = std::move(bytes);
  bag.path_ = path;
  const Scanner::Visit none;
  Scanner scanner(path, none);
  GYROCAL_TRY(
      scanner.records(std::string_view(bag.bytes_).substr(kMagic.size()), false, kMagic.size()));
  for (auto& [id, c] : scanner.connections()) bag.connections_.push_back(std::move(c));
  bag.notes_ = scanner.notes();
  return bag;
}

Status Ros1Bag::for_each(
    const std::string& topic,
    const std::function<void(uint64_t time_ns, std::string_view data)>& visit) const {
  const Scanner::Visit filtered = [&](const BagConnection& c, uint64_t ns, std::string_view data) {
    if (c.topic == topic) visit(ns, data);
  };
  Scanner scanner(path_, filtered);
  return scanner.records(std::string_view(bytes_).substr(kMagic.size()), false, kMagic.size());
}

}  // namespace gyrocal
