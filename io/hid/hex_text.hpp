// Bytes written as hex text, the way people paste them: "05 20 09 76", "0x05, 0x20,",
// "05200976", with #, // and /* */ comments (a C array from a firmware's source reads as is).
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "core/base/result.hpp"

namespace gyrocal::hid {

// `where` names the text in errors ("reports.txt", "reports.txt line 3"); they add the line
// (in a text of several) and column, and the token at fault.
Result<std::vector<uint8_t>> parse_hex_bytes(std::string_view text, const std::string& where);

// A report descriptor file: the binary as sysfs gives it (report_descriptor), or hex text.
Result<std::vector<uint8_t>> descriptor_bytes(const std::string& content, const std::string& path);
// The same, read from the file at `path`.
Result<std::vector<uint8_t>> read_descriptor_file(const std::string& path);

}  // namespace gyrocal::hid
