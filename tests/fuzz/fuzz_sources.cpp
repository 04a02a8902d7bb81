// Fuzz targets of what a source is told and reads: source specs (with the simulator's options
// and the serial line formats they name) and serial lines.
#include <sstream>

#include "io/serial/line_format.hpp"
#include "io/sources/sim_config.hpp"
#include "io/sources/source_spec.hpp"
#include "tests/fuzz/fuzz_targets.hpp"

namespace gyrocal::fuzz {

// A --source argument: parsed, its canonical form parses to itself, and the options of the
// simulator or a serial line format it names are read.
int source_spec(const uint8_t* data, size_t size) {
  auto spec = parse_source_spec(std::string(text_of(data, size)));
  if (!spec) return 0;
  auto again = parse_source_spec(spec->to_string());
  FUZZ_CHECK(again.ok());
  FUZZ_CHECK(again->to_string() == spec->to_string());
  if (spec->kind == "sim") (void)sim_config_from_spec(*spec);
  if (spec->kind == "serial") {
    std::map<std::string, std::string> options;
    for (const auto& [key, value] : spec->options)
      if (is_line_format_option(key)) options[key] = value;
    const auto format = spec->options.count("format") ? spec->options.at("format") : "mongoose";
    (void)line_format(format, options, "fuzz");
  }
  return 0;
}

// What a serial device prints: the first byte picks the line format (mongoose, or csv with
// or without a header), the rest is lines.
int serial_line(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  auto format = line_format(data[0] & 1 ? "csv" : "mongoose", {}, "fuzz");
  FUZZ_CHECK(format.ok());
  LineParser parser(*format);
  std::istringstream lines(std::string(text_of(data + 1, size - 1)));
  std::string line;
  while (std::getline(lines, line)) (void)parser.parse(line);
  return 0;
}

}  // namespace gyrocal::fuzz
