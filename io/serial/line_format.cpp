#include "io/serial/line_format.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <set>

namespace gyrocal {

namespace {

const std::vector<std::string> kChannels = {"t",  "gx", "gy", "gz", "ax",  "ay",
                                            "az", "mx", "my", "mz", "temp"};

bool is_channel(const std::string& s) {
  return std::find(kChannels.begin(), kChannels.end(), s) != kChannels.end();
}

std::string lower_trimmed(std::string_view s) {
  std::string out;
  for (char c : s)
    if (!std::isspace(static_cast<unsigned char>(c)) && c != '"')
      out += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.front()))) s.remove_prefix(1);
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.remove_suffix(1);
  return s;
}

// Tokens split at the separator (runs of blanks for a space separator) and after a ':' inside
// a token ("SEN:12" is "SEN:" then "12", as some firmware forks print it).
std::vector<std::string_view> tokens_of(std::string_view line, char separator) {
  std::vector<std::string_view> out;
  auto push = [&](std::string_view t) {
    t = trim(t);
    const size_t colon = t.find(':');
    if (colon != std::string_view::npos && colon + 1 < t.size()) {
      out.push_back(t.substr(0, colon + 1));
      out.push_back(trim(t.substr(colon + 1)));
    } else {
      out.push_back(t);
    }
  };
  size_t start = 0;
  for (size_t i = 0; i <= line.size(); ++i) {
    const bool at_end = i == line.size();
    const bool split =
        !at_end && (separator == ' ' ? (line[i] == ' ' || line[i] == '\t') : line[i] == separator);
    if (!split && !at_end) continue;
    if (!(separator == ' ' && i == start)) push(line.substr(start, i - start));
    start = i + 1;
  }
  return out;
}

std::optional<double> number(std::string_view t) {
  if (!t.empty() && t.front() == '+') t.remove_prefix(1);
  double x = 0;
  const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), x);
  if (ec != std::errc() || end != t.data() + t.size() || !std::isfinite(x)) return std::nullopt;
  return x;
}

// A header-less csv line's columns, from how many there are.
std::optional<std::vector<std::string>> fields_for_count(size_t n) {
  switch (n) {
    case 3:
      return std::vector<std::string>{"gx", "gy", "gz"};
    case 4:
      return std::vector<std::string>{"t", "gx", "gy", "gz"};
    case 7:
      return std::vector<std::string>{"t", "gx", "gy", "gz", "ax", "ay", "az"};
    case 10:
      return std::vector<std::string>{"t", "gx", "gy", "gz", "ax", "ay", "az", "mx", "my", "mz"};
    case 11:
      return kChannels;
    default:
      return std::nullopt;
  }
}

}  // namespace

std::string line_format_names() {
  return "mongoose, csv";
}

bool is_line_format_option(const std::string& key) {
  static const std::set<std::string> keys = {"prefix",     "separator",   "fields",
                                             "gyro_scale", "accel_scale", "time_scale"};
  return keys.count(key) > 0;
}

Result<LineFormat> line_format(const std::string& name,
                               const std::map<std::string, std::string>& options,
                               const std::string& where) {
  LineFormat f;
  f.name = name;
  if (name == "mongoose") {
    f.prefix = "!ANG:";
    f.fields = {"SEN:", "ax", "ay", "az", "gx", "gy", "gz", "mx", "my", "mz"};
  } else if (name != "csv") {
    return bad_input(
        fmt::format("{}: format '{}' is not one gyrocal knows ({}); or describe the "
                    "lines with format=csv,fields=...,prefix=... (docs/devices.md)",
                    where, name, line_format_names()));
  }
  for (const auto& [key, value] : options) {
    if (!is_line_format_option(key)) continue;
    if (key == "prefix") {
      f.prefix = value;
    } else if (key == "separator") {
      static const std::map<std::string, char> names = {
          {"comma", ','}, {"space", ' '}, {"tab", ' '}, {"semicolon", ';'}};
      const auto it = names.find(value);
      if (it == names.end())
        return bad_input(
            fmt::format("{}: separator={} (write comma, space, tab or semicolon)", where, value));
      f.separator = it->second;
    } else if (key == "fields") {
      f.fields.clear();
      for (std::string_view t : tokens_of(value, ';')) f.fields.emplace_back(t);
    } else {
      auto x = number(value);
      if (!x || *x == 0)
        return bad_input(fmt::format("{}: {}={} must be a nonzero number", where, key, value));
      (key == "gyro_scale"    ? f.gyro_scale
       : key == "accel_scale" ? f.accel_scale
                              : f.time_scale) = *x;
    }
  }
  for (const std::string& field : f.fields)
    if (!is_channel(field) && field != "-" && (field.empty() || field.back() != ':'))
      return bad_input(
          fmt::format("{}: field '{}' is not a channel (t gx gy gz ax ay az mx my mz "
                      "temp), '-' or a marker ending in ':'",
                      where, field));
  return f;
}

LineParser::LineParser(LineFormat format) : format_(std::move(format)) {
  if (!format_.fields.empty()) {
    auto fields = format_.fields;
    format_.fields.clear();
    (void)set_fields(std::move(fields));  // checked by line_format
  }
}

Status LineParser::set_fields(std::vector<std::string> fields) {
  std::set<std::string> named;
  for (const std::string& f : fields)
    if (is_channel(f) && !named.insert(f).second)
      return bad_input(fmt::format("the header names '{}' twice", f));
  for (const char* g : {"gx", "gy", "gz"})
    if (!named.count(g))
      return bad_input(fmt::format("no '{}' among the fields ({} needed)", g, "gx, gy, gz"));
  auto group = [&](std::initializer_list<const char*> names) {
    return std::all_of(names.begin(), names.end(),
                       [&](const char* n) { return named.count(n) > 0; });
  };
  channels_ = {group({"ax", "ay", "az"}), group({"mx", "my", "mz"}), named.count("temp") > 0};
  has_time_ = named.count("t") > 0;
  format_.fields = std::move(fields);
  return ok_status();
}

Result<std::optional<ParsedLine>> LineParser::parse(std::string_view line) {
  line = trim(line);
  if (line.empty() || line.front() == '#') return std::optional<ParsedLine>{};
  if (!format_.prefix.empty()) {
    if (line.substr(0, format_.prefix.size()) != format_.prefix) return std::optional<ParsedLine>{};
    line.remove_prefix(format_.prefix.size());
  }
  const std::vector<std::string_view> tokens = tokens_of(line, format_.separator);
  if (!fields_known()) {
    // A first line of names is a header (csv); otherwise the count says which columns.
    const bool names = !tokens.empty() && !number(tokens.front());
    if (names && !seen_data_) {
      std::vector<std::string> fields;
      for (std::string_view t : tokens) {
        std::string n = lower_trimmed(t);
        fields.push_back(is_channel(n) ? n : "-");
      }
      Status set = set_fields(std::move(fields));
      if (!set)
        return Error{set.error().code,
                     "header line '" + std::string(line) + "': " + set.error().message};
      return std::optional<ParsedLine>{};
    }
    auto by_count = fields_for_count(tokens.size());
    if (!by_count)
      return bad_input(
          fmt::format("{} values and no header line: gyrocal reads 3 (gx,gy,gz), 4 "
                      "(t,gx,gy,gz), 7, 10 or 11 in the replay columns' order; send a "
                      "header line naming them, or give fields=",
                      tokens.size()));
    (void)set_fields(*by_count);
  }
  seen_data_ = true;
  ParsedLine out;
  size_t at = 0;
  std::set<std::string> got;
  for (const std::string& field : format_.fields) {
    if (!field.empty() && field.back() == ':') {
      while (at < tokens.size() && tokens[at] != field) ++at;
      if (at == tokens.size()) return bad_input(fmt::format("no '{}' in the line", field));
      ++at;
      continue;
    }
    if (at >= tokens.size())
      return bad_input(
          fmt::format("{} values, the format needs a value for '{}'", tokens.size(), field));
    const std::string_view token = tokens[at++];
    if (field == "-") continue;
    const auto x = number(token);
    if (!x) return bad_input(fmt::format("'{}' for {} is not a number", token, field));
    Sample& s = out.sample;
    const int k =
        static_cast<int>(std::find(kChannels.begin(), kChannels.end(), field) - kChannels.begin());
    if (k == 0)
      s.t_s = *x * format_.time_scale;
    else if (k <= 3)
      s.gyro_dps[k - 1] = *x * format_.gyro_scale;
    else if (k <= 6)
      s.accel_g[k - 4] = *x * format_.accel_scale;
    else if (k <= 9)
      s.mag[k - 7] = *x;
    else
      s.temp_c = *x;
  }
  out.has_time = has_time_;
  return std::optional<ParsedLine>(out);
}

}  // namespace gyrocal
