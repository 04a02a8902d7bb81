#include "io/hid/report_descriptor.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <map>

namespace gyrocal::hid {

const char* to_string(ReportKind kind) {
  switch (kind) {
    case ReportKind::kInput:
      return "input";
    case ReportKind::kOutput:
      return "output";
    case ReportKind::kFeature:
      return "feature";
  }
  return "?";
}

size_t ReportDescriptor::data_bytes(ReportKind kind, uint8_t report_id) const {
  uint32_t bits = 0;
  for (const ReportField& f : fields)
    if (f.kind == kind && f.report_id == report_id)
      bits = std::max(bits, f.bit_offset + f.bit_size);
  return (bits + 7) / 8;
}

namespace {

// The items' state that persists across main items (§6.2.2.7), pushed and popped as a whole.
struct Globals {
  uint16_t usage_page = 0;
  uint32_t logical_min_raw = 0, logical_max_raw = 0, physical_min_raw = 0, physical_max_raw = 0;
  int logical_min_size = 0, logical_max_size = 0, physical_min_size = 0, physical_max_size = 0;
  int unit_exponent = 0;
  uint32_t unit = 0;
  uint32_t report_size = 0, report_count = 0;
  uint8_t report_id = 0;
};

// The items' state that a main item consumes (§6.2.2.8).
struct Locals {
  std::vector<uint32_t> usages;
  std::optional<uint32_t> usage_min, usage_max;
  void clear() { *this = Locals{}; }
};

int64_t sign_extend(uint32_t raw, int size_bytes) {
  if (size_bytes == 0) return 0;
  const int bits = 8 * size_bytes;
  if (bits >= 32) return static_cast<int32_t>(raw);
  const uint32_t sign = 1u << (bits - 1);
  return static_cast<int64_t>(raw ^ sign) - static_cast<int64_t>(sign);
}

// The unit exponent is a 4-bit two's-complement nibble (0x0E is −2); descriptors that write
// the full signed byte instead (0xFE) are read as the signed number they meant.
int unit_exponent_of(uint32_t raw, int size_bytes) {
  if (raw <= 0xF) return raw >= 8 ? static_cast<int>(raw) - 16 : static_cast<int>(raw);
  return static_cast<int>(sign_extend(raw, size_bytes));
}

// A 1- or 2-byte usage takes the current usage page; a 4-byte one carries its own.
uint32_t full_usage(uint32_t raw, int size_bytes, uint16_t page) {
  return size_bytes == 4 ? raw : usage(page, static_cast<uint16_t>(raw));
}

class Parser {
 public:
  explicit Parser(std::span<const uint8_t> bytes) : bytes_(bytes) {}

  Result<ReportDescriptor> run() {
    size_t at = 0;
    while (at < bytes_.size()) {
      const uint8_t prefix = bytes_[at];
      if (prefix == 0xFE) {  // a long item: skipped (none are defined)
        if (at + 2 >= bytes_.size()) return fault(at, "a long item is cut short");
        at += 3 + bytes_[at + 1];
        continue;
      }
      static constexpr int kSizes[4] = {0, 1, 2, 4};
      const int size = kSizes[prefix & 3];
      if (at + 1 + static_cast<size_t>(size) > bytes_.size())
        return fault(at, fmt::format("item 0x{:02X} needs {} data byte(s), {} left", prefix, size,
                                     bytes_.size() - at - 1));
      uint32_t raw = 0;
      for (int i = 0; i < size; ++i)
        raw |= uint32_t{bytes_[at + 1 + static_cast<size_t>(i)]} << (8 * i);
      const int type = (prefix >> 2) & 3, tag = prefix >> 4;
      Status done =
          type == 0   ? main_item(at, tag, raw)
          : type == 1 ? global_item(at, tag, raw, size)
          : type == 2
              ? local_item(tag, raw, size)
              : Status(fault(at, fmt::format("item 0x{:02X} has the reserved type 3", prefix)));
      if (!done) return done.error();
      at += 1 + static_cast<size_t>(size);
    }
    if (!collections_.empty())
      return bad_input(fmt::format("report descriptor: {} collection(s) left open at its end",
                                   collections_.size()));
    return std::move(out_);
  }

 private:
  Error fault(size_t at, const std::string& what) const {
    return bad_input(fmt::format("report descriptor byte {}: {}", at, what));
  }

  Status global_item(size_t at, int tag, uint32_t raw, int size) {
    Globals& g = globals_;
    switch (tag) {
      case 0x0:
        g.usage_page = static_cast<uint16_t>(raw);
        break;
      case 0x1:
        g.logical_min_raw = raw;
        g.logical_min_size = size;
        break;
      case 0x2:
        g.logical_max_raw = raw;
        g.logical_max_size = size;
        break;
      case 0x3:
        g.physical_min_raw = raw;
        g.physical_min_size = size;
        break;
      case 0x4:
        g.physical_max_raw = raw;
        g.physical_max_size = size;
        break;
      case 0x5:
        g.unit_exponent = unit_exponent_of(raw, size);
        break;
      case 0x6:
        g.unit = raw;
        break;
      case 0x7:
        if (raw == 0 || raw > 32)
          return fault(at,
                       fmt::format("report size {} bits (gyrocal reads fields of 1 to 32)", raw));
        g.report_size = raw;
        break;
      case 0x8:
        if (raw == 0 || raw > 255) return fault(at, fmt::format("report id {} (1 to 255)", raw));
        g.report_id = static_cast<uint8_t>(raw);
        out_.numbered = true;
        break;
      case 0x9:
        g.report_count = raw;
        break;
      case 0xA:
        stack_.push_back(g);
        break;
      case 0xB:
        if (stack_.empty()) return fault(at, "Pop without a Push");
        g = stack_.back();
        stack_.pop_back();
        break;
      default:
        break;  // reserved
    }
    return ok_status();
  }

  Status local_item(int tag, uint32_t raw, int size) {
    switch (tag) {
      case 0x0:
        locals_.usages.push_back(full_usage(raw, size, globals_.usage_page));
        break;
      case 0x1:
        locals_.usage_min = full_usage(raw, size, globals_.usage_page);
        break;
      case 0x2:
        locals_.usage_max = full_usage(raw, size, globals_.usage_page);
        break;
      default:
        break;  // designators, strings, delimiters: not needed to decode values
    }
    return ok_status();
  }

  // The usages a main item's values take, in order: the listed ones, then a range.
  std::vector<uint32_t> usages() const {
    std::vector<uint32_t> u = locals_.usages;
    if (locals_.usage_min && locals_.usage_max && *locals_.usage_max >= *locals_.usage_min &&
        *locals_.usage_max - *locals_.usage_min < 65536)
      for (uint32_t x = *locals_.usage_min; x <= *locals_.usage_max; ++x) u.push_back(x);
    return u;
  }

  Status main_item(size_t at, int tag, uint32_t raw) {
    if (tag == 0xA) {  // Collection
      const std::vector<uint32_t> u = usages();
      collections_.push_back({static_cast<uint8_t>(raw), u.empty() ? 0 : u.front()});
    } else if (tag == 0xC) {  // End Collection
      if (collections_.empty()) return fault(at, "End Collection without a Collection");
      collections_.pop_back();
    } else if (tag == 0x8 || tag == 0x9 || tag == 0xB) {
      const ReportKind kind = tag == 0x8   ? ReportKind::kInput
                              : tag == 0x9 ? ReportKind::kOutput
                                           : ReportKind::kFeature;
      Status added = add_fields(at, kind, raw);
      if (!added) return added;
    }
    locals_.clear();
    return ok_status();
  }

  Status add_fields(size_t at, ReportKind kind, uint32_t flags) {
    const Globals& g = globals_;
    if (g.report_size == 0) return fault(at, "a main item before any Report Size");
    uint32_t& offset = offsets_[{kind, g.report_id}];
    ReportField f;
    f.kind = kind;
    f.report_id = g.report_id;
    f.bit_size = g.report_size;
    f.flags = flags;
    f.logical_min = sign_extend(g.logical_min_raw, g.logical_min_size);
    // A maximum is signed only beside a negative minimum: "0x26 0xFF 0xFF" after a minimum of
    // 0 is 65535, as every host reads it.
    f.logical_max = f.logical_min < 0 ? sign_extend(g.logical_max_raw, g.logical_max_size)
                                      : static_cast<int64_t>(g.logical_max_raw);
    const int64_t pmin = sign_extend(g.physical_min_raw, g.physical_min_size);
    const int64_t pmax = pmin < 0 ? sign_extend(g.physical_max_raw, g.physical_max_size)
                                  : static_cast<int64_t>(g.physical_max_raw);
    if ((pmin != 0 || pmax != 0) && (pmin != f.logical_min || pmax != f.logical_max))
      f.physical = std::make_pair(pmin, pmax);
    f.unit_exponent = g.unit_exponent;
    f.unit = g.unit;
    f.collections = collections_;
    f.item_offset = at;
    const std::vector<uint32_t> u = usages();
    const bool variable = flags & 2, constant = flags & 1;
    if (!variable && !constant) f.selectors = u;
    for (uint32_t i = 0; i < g.report_count; ++i) {
      ReportField one = f;
      one.bit_offset = offset;
      if (variable && !constant && !u.empty()) one.usage = u[std::min<size_t>(i, u.size() - 1)];
      offset += g.report_size;
      if (offset > 8 * 4096) return fault(at, "a report longer than 4096 bytes");
      out_.fields.push_back(std::move(one));
    }
    return ok_status();
  }

  std::span<const uint8_t> bytes_;
  Globals globals_;
  std::vector<Globals> stack_;
  Locals locals_;
  std::vector<Collection> collections_;
  std::map<std::pair<ReportKind, uint8_t>, uint32_t> offsets_;
  ReportDescriptor out_;
};

}  // namespace

Result<ReportDescriptor> parse_report_descriptor(std::span<const uint8_t> bytes) {
  if (bytes.empty()) return bad_input("report descriptor: empty");
  return Parser(bytes).run();
}

int64_t extract_bits(std::span<const uint8_t> data, uint32_t bit_offset, uint32_t bit_size,
                     bool is_signed) {
  uint64_t v = 0;
  for (uint32_t i = 0; i < bit_size; ++i) {
    const uint32_t bit = bit_offset + i;
    if (bit / 8 < data.size() && (data[bit / 8] >> (bit % 8) & 1)) v |= uint64_t{1} << i;
  }
  if (is_signed && bit_size < 64 && (v >> (bit_size - 1) & 1)) v |= ~uint64_t{0} << bit_size;
  return static_cast<int64_t>(v);
}

void insert_bits(std::span<uint8_t> data, uint32_t bit_offset, uint32_t bit_size, int64_t value) {
  const auto v = static_cast<uint64_t>(value);
  for (uint32_t i = 0; i < bit_size; ++i) {
    const uint32_t bit = bit_offset + i;
    if (bit / 8 >= data.size()) return;
    const auto mask = static_cast<uint8_t>(1u << (bit % 8));
    data[bit / 8] =
        static_cast<uint8_t>((v >> i & 1) ? data[bit / 8] | mask : data[bit / 8] & ~mask);
  }
}

}  // namespace gyrocal::hid
