#include "io/hid/vendor_layout.hpp"

#include <fmt/format.h>

#include <toml++/toml.h>

#include <array>
#include <cmath>
#include <set>

#include "io/files/atomic_file.hpp"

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

}  // namespace

Result<Layout> parse_vendor_layout(const std::string& text, const std::string& origin) {
  toml::table root;
  try {
    root = toml::parse(text, origin);
  } catch (const toml::parse_error& e) {
    return bad_input(fmt::format("{}:{}: {}", origin, e.source().begin.line, e.description()));
  }
  for (const auto& [key, node] : root)
    if (key.str() != "report_id" && key.str() != "field")
      return bad_input(at(origin, node) +
                       fmt::format("unknown key '{}' (known: report_id, field)", key.str()));
  Layout layout;
  int64_t report_id = 0;
  if (const toml::node* id = root.get("report_id")) {
    // value_exact: an integer node only (value<int64_t> would convert a float, out of range).
    const auto v = id->value_exact<int64_t>();
    if (!v || *v < 0 || *v > 255)
      return bad_input(at(origin, *id) + "report_id must be an integer from 0 (unnumbered) to 255");
    report_id = *v;
  }
  layout.numbered = report_id > 0;
  const toml::array* fields = root["field"].as_array();
  if (!fields || fields->empty())
    return bad_input(origin + ": no [[field]] tables; a layout needs gx, gy and gz at least");
  std::set<std::string> named;
  size_t bytes = 0;
  for (const toml::node& node : *fields) {
    const toml::table* t = node.as_table();
    if (!t) return bad_input(at(origin, node) + "each field must be a [[field]] table");
    for (const auto& [key, value] : *t) {
      static const std::set<std::string> known = {"channel", "offset", "type",
                                                  "endian",  "scale",  "add"};
      if (!known.count(std::string(key.str())))
        return bad_input(at(origin, value) +
                         fmt::format("unknown key '{}' in a field (known: "
                                     "channel, offset, type, endian, scale, add)",
                                     key.str()));
    }
    auto text_of = [&](const char* key, const char* fallback) -> Result<std::string> {
      const toml::node* n = t->get(key);
      if (!n) {
        if (fallback) return std::string(fallback);
        return bad_input(at(origin, node) + fmt::format("a field needs '{}'", key));
      }
      const auto v = n->value<std::string>();
      if (!v) return bad_input(at(origin, *n) + fmt::format("'{}' must be a string", key));
      return *v;
    };
    auto number_of = [&](const char* key, std::optional<double> fallback) -> Result<double> {
      const toml::node* n = t->get(key);
      if (!n) {
        if (fallback) return *fallback;
        return bad_input(at(origin, node) + fmt::format("a field needs '{}'", key));
      }
      const auto v = n->value<double>();
      if (!v || n->is_boolean() || !std::isfinite(*v))
        return bad_input(at(origin, *n) + fmt::format("'{}' must be a finite number", key));
      return *v;
    };
    auto channel_name = text_of("channel", nullptr);
    if (!channel_name) return channel_name.error();
    const auto channel = channel_named(*channel_name);
    if (!channel)
      return bad_input(at(origin, node) +
                       fmt::format("channel '{}' is not one of gx gy gz ax ay az mx "
                                   "my mz temp",
                                   *channel_name));
    if (!named.insert(*channel_name).second)
      return bad_input(at(origin, node) + fmt::format("channel '{}' appears twice", *channel_name));
    auto type_name = text_of("type", nullptr);
    if (!type_name) return type_name.error();
    const TypeName* type = nullptr;
    for (const TypeName& k : kTypes)
      if (*type_name == k.name) type = &k;
    if (!type)
      return bad_input(at(origin, node) + fmt::format("type '{}' is not one of i8 u8 i16 u16 i32 "
                                                      "u32 f32 f64",
                                                      *type_name));
    auto endian = text_of("endian", "little");
    if (!endian) return endian.error();
    if (*endian != "little" && *endian != "big")
      return bad_input(at(origin, node) + "endian must be \"little\" or \"big\"");
    auto offset = number_of("offset", std::nullopt);
    if (!offset) return offset.error();
    if (!(*offset >= 0 && *offset <= 4095) || *offset != std::floor(*offset))
      return bad_input(at(origin, node) + "offset must be a whole number of bytes from 0 to 4095");
    auto scale = number_of("scale", 1.0);
    if (!scale) return scale.error();
    if (*scale == 0) return bad_input(at(origin, node) + "scale must not be 0");
    auto add = number_of("add", 0.0);
    if (!add) return add.error();
    LayoutField f;
    f.channel = *channel;
    f.report_id = static_cast<uint8_t>(report_id);
    f.bit_offset = static_cast<uint32_t>(*offset) * 8;
    f.bit_size = type->bits;
    f.encoding = type->encoding;
    f.big_endian = *endian == "big";
    f.scale = *scale;
    f.offset = *add;
    f.origin = fmt::format("{} line {}: {} {}-endian at byte {}", origin, node.source().begin.line,
                           type->name, *endian, static_cast<int64_t>(*offset));
    bytes = std::max(bytes, static_cast<size_t>(*offset) + type->bits / 8);
    layout.fields.push_back(f);
  }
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
  layout.data_bytes[static_cast<uint8_t>(report_id)] = bytes;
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
