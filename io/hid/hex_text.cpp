#include "io/hid/hex_text.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>

#include "io/files/atomic_file.hpp"

namespace gyrocal::hid {

namespace {
int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return c >= 'a' && c <= 'f' ? c - 'a' + 10 : -1;
}
bool separator(char c) {
  return std::isspace(static_cast<unsigned char>(c)) || c == ',' || c == '{' || c == '}' ||
         c == ';' || c == ':' || c == '-';
}
// "line 3 column 7" of offset i ("column 7" in a text of one line).
std::string position(std::string_view text, size_t i) {
  const size_t line =
      1 + static_cast<size_t>(std::count(text.begin(), text.begin() + static_cast<long>(i), '\n'));
  const size_t start = text.rfind('\n', i == 0 ? 0 : i - 1);
  const size_t column = start == std::string_view::npos || i == 0 ? i + 1 : i - start;
  if (text.find('\n') == std::string_view::npos) return fmt::format("column {}", column);
  return fmt::format("line {} column {}", line, column);
}
}  // namespace

Result<std::vector<uint8_t>> parse_hex_bytes(std::string_view text, const std::string& where) {
  std::vector<uint8_t> out;
  size_t i = 0;
  while (i < text.size()) {
    if (separator(text[i])) {
      ++i;
      continue;
    }
    if (text[i] == '#' || text.substr(i, 2) == "//") {
      i = text.find('\n', i);
      if (i == std::string_view::npos) break;
      continue;
    }
    if (text.substr(i, 2) == "/*") {
      const size_t end = text.find("*/", i + 2);
      if (end == std::string_view::npos)
        return bad_input(
            fmt::format("{} {}: a /* comment that never ends", where, position(text, i)));
      i = end + 2;
      continue;
    }
    size_t end = i;
    while (end < text.size() && !separator(text[end]) && text[end] != '#' && text[end] != '/')
      ++end;
    std::string_view token = text.substr(i, end - i);
    const bool prefixed =
        token.size() > 2 && token[0] == '0' && (token[1] == 'x' || token[1] == 'X');
    std::string_view digits = prefixed ? token.substr(2) : token;
    const bool all_hex = !digits.empty() && std::all_of(digits.begin(), digits.end(),
                                                        [](char c) { return hex_digit(c) >= 0; });
    if (!all_hex || (prefixed && digits.size() > 2) ||
        (!prefixed && digits.size() % 2 != 0 && digits.size() > 1))
      return bad_input(
          fmt::format("{} {}: '{}' is not a hex byte (write bytes as 05 20, 0x05, 0x20 or 0520)",
                      where, position(text, i), token));
    if (digits.size() <= 2) {
      out.push_back(static_cast<uint8_t>(digits.size() == 1
                                             ? hex_digit(digits[0])
                                             : hex_digit(digits[0]) * 16 + hex_digit(digits[1])));
    } else {
      for (size_t k = 0; k < digits.size(); k += 2)
        out.push_back(static_cast<uint8_t>(hex_digit(digits[k]) * 16 + hex_digit(digits[k + 1])));
    }
    i = end;
  }
  return out;
}

Result<std::vector<uint8_t>> descriptor_bytes(const std::string& content, const std::string& path) {
  // Text is printable ASCII and whitespace; every binary descriptor starts with an item prefix
  // such as 0x05 (Usage Page) or 0x06, which is neither.
  const bool text = std::all_of(content.begin(), content.end(), [](char c) {
    const auto u = static_cast<unsigned char>(c);
    return (u >= 0x20 && u < 0x7F) || u == '\n' || u == '\r' || u == '\t';
  });
  if (!text) return std::vector<uint8_t>(content.begin(), content.end());
  auto bytes = parse_hex_bytes(content, path);
  if (bytes && bytes->empty()) return bad_input(path + ": no bytes in it");
  return bytes;
}

Result<std::vector<uint8_t>> read_descriptor_file(const std::string& path) {
  auto content = read_file(path);
  if (!content)
    return Error{content.error().code,
                 content.error().message + " (a report descriptor: binary, or hex text)"};
  return descriptor_bytes(*content, path);
}

}  // namespace gyrocal::hid
