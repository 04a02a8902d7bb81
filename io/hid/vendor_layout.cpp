#include "io/hid/vendor_layout.hpp"

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <set>

#include "io/files/atomic_file.hpp"
#include "io/formats/toml_text.hpp"

namespace gyrocal::hid {

namespace {

struct TypeName {
  const char* name;
  Encoding encoding;
  uint32_t bits;
};
constexpr std::array<TypeName, 8> kTypes = {{{"i8", Encoding::kSigned, 8},
                                             {"u8", Encoding::kUnsigned, 8},
                                             {"i16", Encoding::kSigned, 16},
                                             {"u16", Encoding::kUnsigned, 16},
                                             {"i32", Encoding::kSigned, 32},
                                             {"u32", Encoding::kUnsigned, 32},
                                             {"f32", Encoding::kFloat32, 32},
                                             {"f64", Encoding::kFloat64, 64}}};

std::string at(const std::string& origin, const toml::node& node) {
  return fmt::format("{}:{}: ", origin, node.source().begin.line);
}

// The keys of one [[field]] table, read with errors that name the file and line.
class FieldTable {
 public:
  FieldTable(const toml::node& node, const toml::table& table, const std::string& origin)
      : node_(node), table_(table), origin_(origin) {}

  Status only_known_keys() const {
    static const std::set<std::string> known = {"channel", "offset", "type",
                                                "endian",  "scale",  "add"};
    for (const auto& [key, value] : table_)
      if (!known.count(std::string(key.str())))
        return bad_input(at(origin_, value) +
                         fmt::format("unknown key '{}' in a field (known: "
                                     "channel, offset, type, endian, scale, add)",
                                     key.str()));
    return ok_status();
  }

  Result<std::string> text(const char* key, const char* fallback) const {
    const toml::node* n = table_.get(key);
    if (!n) {
      if (fallback) return std::string(fallback);
      return bad_input(where() + fmt::format("a field needs '{}'", key));
    }
    const auto v = n->value<std::string>();
    if (!v) return bad_input(at(origin_, *n) + fmt::format("'{}' must be a string", key));
    return *v;
  }

  Result<double> number(const char* key, std::optional<double> fallback) const {
    const toml::node* n = table_.get(key);
    if (!n) {
      if (fallback) return *fallback;
      return bad_input(where() + fmt::format("a field needs '{}'", key));
    }
    const auto v = n->value<double>();
    if (!v || n->is_boolean() || !std::isfinite(*v))
      return bad_input(at(origin_, *n) + fmt::format("'{}' must be a finite number", key));
    return *v;
  }

  Result<const TypeName*> type() const {
    auto name = text("type", nullptr);
    if (!name) return name.error();
    for (const TypeName& k : kTypes)
      if (*name == k.name) return &k;
    return bad_input(where() +
                     fmt::format("type '{}' is not one of i8 u8 i16 u16 i32 u32 f32 f64", *name));
  }

  std::string where() const { return at(origin_, node_); }
  int64_t line() const { return node_.source().begin.line; }

 private:
  const toml::node& node_;
  const toml::table& table_;
  const std::string& origin_;
};

// One [[field]]: its channel (not one already `named`), type, byte order, offset and scaling.
Result<LayoutField> parse_field(const toml::node& node, const std::string& origin,
                                uint8_t report_id, std::set<std::string>& named) {
  const toml::table* t = node.as_table();
  if (!t) return bad_input(at(origin, node) + "each field must be a [[field]] table");
  const FieldTable field(node, *t, origin);
  GYROCAL_TRY(field.only_known_keys());
  auto channel_name = field.text("channel", nullptr);
  if (!channel_name) return channel_name.error();
  const auto channel = channel_named(*channel_name);
  if (!channel)
    return bad_input(
        field.where() +
        fmt::format("channel '{}' is not one of gx gy gz ax ay az mx my mz temp", *channel_name));
  if (!named.insert(*channel_name).second)
    return bad_input(field.where() + fmt::format("channel '{}' appears twice", *channel_name));
  auto type = field.type();
  if (!type) return type.error();
  auto endian = field.text("endian", "little");
  if (!endian) return endian.error();
  if (*endian != "little" && *endian != "big")
    return bad_input(field.where() + "endian must be \"little\" or \"big\"");
  auto offset = field.number("offset", std::nullopt);
  if (!offset) return offset.error();
  if (!(*offset >= 0 && *offset <= 4095) || *offset != std::floor(*offset))
    return bad_input(field.where() + "offset must be a whole number of bytes from 0 to 4095");
  auto scale = field.number("scale", 1.0);
  if (!scale) return scale.error();
  if (*scale == 0) return bad_input(field.where() + "scale must not be 0");
  auto add = field.number("add", 0.0);
  if (!add) return add.error();
  LayoutField f;
  f.channel = *channel;
  f.report_id = report_id;
  f.bit_offset = static_cast<uint32_t>(*offset) * 8;
  f.bit_size = (*type)->bits;
  f.encoding = (*type)->encoding;
  f.big_endian = *endian == "big";
  f.scale = *scale;
  f.offset = *add;
  f.origin = fmt::format("{} line {}: {} {}-endian at byte {}", origin, field.line(), (*type)->name,
                         *endian, static_cast<int64_t>(*offset));
  return f;
}

Result<uint8_t> read_report_id(const toml::table& root, const std::string& origin) {
  const toml::node* id = root.get("report_id");
  if (!id) return uint8_t{0};
  // value_exact: an integer node only (value<int64_t> would convert a float, out of range).
  const auto v = id->value_exact<int64_t>();
  if (!v || *v < 0 || *v > 255)
    return bad_input(at(origin, *id) + "report_id must be an integer from 0 (unnumbered) to 255");
  return static_cast<uint8_t>(*v);
}

// gx, gy and gz always; the accelerometer's and the magnetometer's axes all three or none.
Status check_channels(const std::set<std::string>& named, const std::string& origin) {
  for (const char* axis : {"gx", "gy", "gz"})
    if (!named.count(axis))
      return bad_input(
          fmt::format("{}: no field for {}; a layout needs gx, gy and gz", origin, axis));
  for (const auto& group : {std::array<const char*, 3>{"ax", "ay", "az"},
                            std::array<const char*, 3>{"mx", "my", "mz"}}) {
    const int n =
        static_cast<int>(named.count(group[0]) + named.count(group[1]) + named.count(group[2]));
    if (n != 0 && n != 3)
      return bad_input(fmt::format("{}: {}, {} and {} go together; give all three or none", origin,
                                   group[0], group[1], group[2]));
  }
  return ok_status();
}

}  // namespace

Result<Layout> parse_vendor_layout(const std::string& text, const std::string& origin) {
  auto parsed = parse_toml(text, origin);
  if (!parsed) return parsed.error();
  const toml::table& root = *parsed;
  for (const auto& [key, node] : root)
    if (key.str() != "report_id" && key.str() != "field")
      return bad_input(at(origin, node) +
                       fmt::format("unknown key '{}' (known: report_id, field)", key.str()));
  auto report_id = read_report_id(root, origin);
  if (!report_id) return report_id.error();
  Layout layout;
  layout.numbered = *report_id > 0;
  const toml::array* fields = root["field"].as_array();
  if (!fields || fields->empty())
    return bad_input(origin + ": no [[field]] tables; a layout needs gx, gy and gz at least");
  std::set<std::string> named;
  size_t bytes = 0;
  for (const toml::node& node : *fields) {
    auto field = parse_field(node, origin, *report_id, named);
    if (!field) return field.error();
    bytes = std::max(bytes, static_cast<size_t>(field->bit_offset / 8 + field->bit_size / 8));
    layout.fields.push_back(*field);
  }
  GYROCAL_TRY(check_channels(named, origin));
  layout.data_bytes[*report_id] = bytes;
  return layout;
}

Result<Layout> read_vendor_layout(const std::string& path) {
  auto text = read_file(path);
  if (!text)
    return Error{text.error().code,
                 text.error().message + " (the layout file of a vendor-defined HID device)"};
  return parse_vendor_layout(*text, path);
}

}  // namespace gyrocal::hid
