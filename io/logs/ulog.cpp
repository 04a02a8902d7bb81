#include "io/logs/ulog.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <charconv>
#include <cstring>
#include <map>

#include "io/files/atomic_file.hpp"
#include "io/logs/little_endian.hpp"

namespace gyrocal {

namespace {

constexpr char kMagic[7] = {'U', 'L', 'o', 'g', 0x01, 0x12, 0x35};
constexpr unsigned char kSyncMagic[8] = {0x2F, 0x73, 0x13, 0x20, 0x25, 0x0C, 0xBB, 0x12};
constexpr size_t kHeaderBytes = 16, kMessageHeaderBytes = 3;
// A nested format deeper than this is a cycle or a damaged definition.
constexpr int kMaxNesting = 16;

struct Primitive {
  const char* name;
  ULogType type;
  size_t size;
};
constexpr Primitive kPrimitives[] = {
    {"int8_t", ULogType::kInt8, 1},   {"uint8_t", ULogType::kUInt8, 1},
    {"int16_t", ULogType::kInt16, 2}, {"uint16_t", ULogType::kUInt16, 2},
    {"int32_t", ULogType::kInt32, 4}, {"uint32_t", ULogType::kUInt32, 4},
    {"int64_t", ULogType::kInt64, 8}, {"uint64_t", ULogType::kUInt64, 8},
    {"float", ULogType::kFloat, 4},   {"double", ULogType::kDouble, 8},
    {"bool", ULogType::kBool, 1},     {"char", ULogType::kChar, 1}};

const Primitive* primitive(std::string_view name) {
  for (const Primitive& p : kPrimitives)
    if (name == p.name) return &p;
  return nullptr;
}

// A switch, not a search of kPrimitives: every field of every message read asks.
size_t size_of(ULogType type) {
  switch (type) {
    case ULogType::kInt16:
    case ULogType::kUInt16:
      return 2;
    case ULogType::kInt32:
    case ULogType::kUInt32:
    case ULogType::kFloat:
      return 4;
    case ULogType::kInt64:
    case ULogType::kUInt64:
    case ULogType::kDouble:
      return 8;
    default:
      return 1;
  }
}

// A format message's text as written: "name:type field;type[n] field;…".
struct RawField {
  std::string type, name;
  size_t count = 1;
  bool array = false;
};
struct RawFormat {
  std::string name;
  std::vector<RawField> fields;
};

Result<RawFormat> parse_format(std::string_view text) {
  RawFormat out;
  const size_t colon = text.find(':');
  if (colon == std::string_view::npos || colon == 0)
    return bad_input("a format without its name ('name:type field;…'): " + std::string(text));
  out.name = std::string(text.substr(0, colon));
  std::string_view rest = text.substr(colon + 1);
  while (!rest.empty()) {
    const size_t end = rest.find(';');
    std::string_view item = rest.substr(0, end);
    rest = end == std::string_view::npos ? std::string_view() : rest.substr(end + 1);
    if (item.empty()) continue;
    const size_t space = item.rfind(' ');
    if (space == std::string_view::npos || space == 0 || space + 1 == item.size())
      return bad_input("format " + out.name + ": a field is not 'type name': " + std::string(item));
    RawField f;
    f.name = std::string(item.substr(space + 1));
    std::string_view type = item.substr(0, space);
    if (const size_t open = type.find('['); open != std::string_view::npos) {
      const size_t close = type.find(']', open);
      size_t n = 0;
      const auto [ptr, ec] =
          std::from_chars(type.data() + open + 1, type.data() + std::min(close, type.size()), n);
      if (close == std::string_view::npos || ec != std::errc() || ptr != type.data() + close ||
          n == 0 || n > 65535)
        return bad_input("format " + out.name + ": field " + f.name + " has a bad array size");
      f.count = n;
      f.array = true;
      type = type.substr(0, open);
    }
    f.type = std::string(type);
    out.fields.push_back(std::move(f));
  }
  if (out.fields.empty()) return bad_input("format " + out.name + " has no field");
  return out;
}

bool is_padding(const std::string& name) {
  return name.rfind("_padding", 0) == 0;
}

// Formats flattened to primitive fields, nested ones by name, with their sizes.
class Flattener {
 public:
  explicit Flattener(const std::map<std::string, RawFormat>& raw) : raw_(raw) {}

  // The format's size, its fields appended to `out` under `prefix` at `base`.
  Result<size_t> flatten(const std::string& name, const std::string& prefix, size_t base,
                         std::vector<ULogField>* out, int depth) {
    if (depth > kMaxNesting) return bad_input("format " + name + " nests too deep (a cycle?)");
    const auto it = raw_.find(name);
    if (it == raw_.end()) return bad_input("no format " + name);
    size_t offset = 0;
    for (const RawField& f : it->second.fields) {
      if (const Primitive* p = primitive(f.type)) {
        if (out && !is_padding(f.name))
          out->push_back({prefix + f.name, p->type, base + offset, f.count});
        offset += p->size * f.count;
      } else {
        for (size_t i = 0; i < f.count; ++i) {
          const std::string inner =
              prefix + f.name + (f.array ? fmt::format("[{}]", i) : std::string()) + ".";
          auto size = flatten(f.type, inner, base + offset, out, depth + 1);
          if (!size) return size.error();
          offset += *size;
          if (offset > 1 << 20) return bad_input("format " + name + " is too large");
        }
      }
      if (offset > 1 << 20) return bad_input("format " + name + " is too large");
    }
    return offset;
  }

 private:
  const std::map<std::string, RawFormat>& raw_;
};

// A trailing padding field is left out of data messages: the bytes a payload must hold.
size_t data_size_of(const RawFormat& raw, size_t size) {
  size_t trailing = 0;
  for (auto f = raw.fields.rbegin(); f != raw.fields.rend() && is_padding(f->name); ++f) {
    const Primitive* p = primitive(f->type);
    if (!p) break;
    trailing += p->size * f->count;
  }
  return size - std::min(size, trailing);
}

struct Subscription {
  std::string name;
  uint8_t instance = 0;
};

// The data messages of each msg_id, as their payloads' offsets (after the msg_id), in file
// order: kept by id as they come, a long log's millions of messages each stored once.
class DataByTopic {
 public:
  void add(uint16_t msg_id, uint64_t offset) {
    if (last_ == nullptr || msg_id != last_id_) {
      last_ = &by_id_[msg_id];
      last_id_ = msg_id;
    }
    last_->push_back(offset);
  }
  std::map<uint16_t, std::vector<uint64_t>>& by_id() { return by_id_; }

 private:
  std::map<uint16_t, std::vector<uint64_t>> by_id_;
  std::vector<uint64_t>* last_ = nullptr;
  uint16_t last_id_ = 0;
};

}  // namespace

bool is_ulog(std::string_view head) {
  return head.substr(0, 7) == std::string_view(kMagic, 7);
}

const ULogField* ULogFormat::field(std::string_view name) const {
  for (const ULogField& f : fields)
    if (f.name == name) return &f;
  return nullptr;
}

std::string ULogTopic::label() const {
  return instance == 0 ? name : fmt::format("{}:{}", name, instance);
}

const ULogTopic* ULog::topic(std::string_view label) const {
  std::string_view name = label;
  unsigned instance = 0;
  if (const size_t colon = label.rfind(':'); colon != std::string_view::npos) {
    const auto [ptr, ec] =
        std::from_chars(label.data() + colon + 1, label.data() + label.size(), instance);
    if (ec != std::errc() || ptr != label.data() + label.size() || instance > 255) return nullptr;
    name = label.substr(0, colon);
  }
  for (const ULogTopic& t : topics_)
    if (t.name == name && t.instance == instance) return &t;
  return nullptr;
}

std::string_view ULog::payload(uint64_t offset, const ULogFormat& format) const {
  const std::string_view all(bytes_);
  if (offset > all.size()) return {};
  return all.substr(offset, std::min<uint64_t>(format.size, all.size() - offset));
}

std::optional<double> ULog::number(std::string_view payload, const ULogField& field, size_t index) {
  const size_t width = size_of(field.type);
  if (index >= field.count) return std::nullopt;
  const size_t at = field.offset + index * width;
  if (at + width > payload.size()) return std::nullopt;
  const uint64_t raw = little_endian(payload, at, width);
  switch (field.type) {
    case ULogType::kInt8:
      return static_cast<double>(static_cast<int8_t>(raw));
    case ULogType::kInt16:
      return static_cast<double>(static_cast<int16_t>(raw));
    case ULogType::kInt32:
      return static_cast<double>(static_cast<int32_t>(raw));
    case ULogType::kInt64:
      return static_cast<double>(static_cast<int64_t>(raw));
    case ULogType::kFloat:
      return static_cast<double>(std::bit_cast<float>(static_cast<uint32_t>(raw)));
    case ULogType::kDouble:
      return std::bit_cast<double>(raw);
    default:
      return static_cast<double>(raw);
  }
}

Result<ULog> ULog::read(const std::string& path) {
  auto bytes = read_file(path);
  if (!bytes) return bytes.error();
  return parse(std::move(*bytes), path);
}

Result<ULog> ULog::parse(std::string bytes, const std::string& path) {
  ULog log;
  log.bytes_ = std::move(bytes);
  const std::string_view all(log.bytes_);
  if (all.size() < kHeaderBytes || !is_ulog(all))
    return bad_input(path + ": not a ULog file (no 'ULog' header)");
  log.version_ = static_cast<unsigned char>(all[7]);

  std::map<std::string, RawFormat> raw_formats;
  std::map<uint16_t, Subscription> subscriptions;
  DataByTopic data;
  std::vector<uint64_t> appended;  // where appended data starts, in order
  uint64_t dropouts = 0, dropout_ms = 0, damaged = 0, skipped_bytes = 0, unknown = 0;
  bool cut_off = false;
  size_t pos = kHeaderBytes;
  bool first = true;
  while (pos + kMessageHeaderBytes <= all.size()) {
    // A message that runs over the start of appended data was cut there: the appended data
    // goes on from its offset.
    while (!appended.empty() && appended.front() <= pos) appended.erase(appended.begin());
    const size_t size = little_endian(all, pos, 2);
    const char type = all[pos + 2];
    const size_t body = pos + kMessageHeaderBytes;
    if (!appended.empty() && body + size > appended.front()) {
      pos = appended.front();
      continue;
    }
    if (type == 0 || size == 0) {  // not a message: damaged, to the next sync message
      ++damaged;
      const std::string_view sync(reinterpret_cast<const char*>(kSyncMagic), 8);
      const size_t found = all.find(sync, pos + 1);
      const size_t next = found == std::string_view::npos ? all.size() : found + 8;
      skipped_bytes += next - pos;
      pos = next;
      continue;
    }
    if (body + size > all.size()) {
      cut_off = true;
      break;
    }
    const std::string_view m = all.substr(body, size);
    switch (type) {
      case 'B':
        if (!first) break;
        if (size >= 40) {
          if ((static_cast<unsigned char>(m[8]) & ~1u) != 0 ||
              std::any_of(m.begin() + 9, m.begin() + 16, [](char c) { return c != 0; }))
            return bad_input(path +
                             ": the log sets incompatible flags this reader does not know (a "
                             "newer ULog version)");
          if (static_cast<unsigned char>(m[8]) & 1u)
            for (int i = 0; i < 3; ++i)
              if (const uint64_t at = little_endian(m, 16 + 8 * static_cast<size_t>(i), 8);
                  at > pos)
                appended.push_back(at);
          std::sort(appended.begin(), appended.end());
        }
        break;
      case 'F': {
        auto format = parse_format(m);
        if (!format) return Error{ErrorCode::kBadInput, path + ": " + format.error().message};
        raw_formats[format->name] = std::move(*format);
        break;
      }
      case 'A':
        if (size >= 4)
          subscriptions[static_cast<uint16_t>(little_endian(m, 1, 2))] = {
              std::string(m.substr(3)), static_cast<uint8_t>(m[0])};
        break;
      case 'D':
        if (size >= 2) data.add(static_cast<uint16_t>(little_endian(m, 0, 2)), body + 2);
        break;
      case 'O':
        ++dropouts;
        if (size >= 2) dropout_ms += little_endian(m, 0, 2);
        break;
      case 'I':
      case 'M':
      case 'P':
      case 'Q':
      case 'L':
      case 'C':
      case 'S':
      case 'R':
        break;  // info, parameters, logged strings, sync: not needed
      default:  // a type the specification does not define: skipped, as it asks
        ++unknown;
        break;
    }
    first = false;
    pos = body + size;
  }
  if (pos < all.size() && !cut_off && pos + kMessageHeaderBytes > all.size()) cut_off = true;

  // The topics, each with its flattened format and its data messages.
  Flattener flattener(raw_formats);
  std::map<std::string, size_t> format_index;
  std::map<uint16_t, size_t> topic_of;
  for (const auto& [msg_id, sub] : subscriptions) {
    auto known = format_index.find(sub.name);
    if (known == format_index.end()) {
      ULogFormat f;
      f.name = sub.name;
      auto size = flattener.flatten(sub.name, "", 0, &f.fields, 0);
      if (!size) {
        log.notes_.push_back(fmt::format("topic {} not read: {}", sub.name, size.error().message));
        continue;
      }
      f.size = *size;
      f.data_size = data_size_of(raw_formats.at(sub.name), *size);
      known = format_index.emplace(sub.name, log.formats_.size()).first;
      log.formats_.push_back(std::move(f));
    }
    topic_of[msg_id] = log.topics_.size();
    log.topics_.push_back({sub.name, sub.instance, msg_id, known->second, {}});
  }
  uint64_t unsubscribed = 0, wrong_size = 0;
  for (auto& [msg_id, offsets] : data.by_id()) {
    const auto t = topic_of.find(msg_id);
    if (t == topic_of.end()) {
      unsubscribed += offsets.size();
      continue;
    }
    ULogTopic& topic = log.topics_[t->second];
    const ULogFormat& format = log.formats_[topic.format];
    // Each payload's size from its message's header, 5 bytes before it (size, type, msg_id).
    size_t kept = 0;
    for (const uint64_t offset : offsets) {
      const size_t size = little_endian(all, offset - 5, 2) - 2;
      if (size < format.data_size || size > format.size) {
        ++wrong_size;
        continue;
      }
      offsets[kept++] = offset;
    }
    offsets.resize(kept);
    topic.messages = std::move(offsets);
  }
  if (dropouts > 0)
    log.notes_.push_back(
        fmt::format("{} dropouts: the logger lost {} ms of data", dropouts, dropout_ms));
  if (damaged > 0)
    log.notes_.push_back(
        fmt::format("{} damaged stretches ({} bytes) skipped to the next sync message", damaged,
                    skipped_bytes));
  if (wrong_size > 0)
    log.notes_.push_back(
        fmt::format("{} data messages skipped: their size is not their format's", wrong_size));
  if (unsubscribed > 0)
    log.notes_.push_back(
        fmt::format("{} data messages skipped: of no topic the log declares", unsubscribed));
  if (unknown > 0)
    log.notes_.push_back(
        fmt::format("{} messages of a type the format does not define: skipped", unknown));
  if (cut_off)
    log.notes_.push_back(fmt::format(
        "the last message is cut off at byte {} (the log ends mid-message): read as far as it goes",
        pos));
  return log;
}

}  // namespace gyrocal
