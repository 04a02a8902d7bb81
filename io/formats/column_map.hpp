// How a log that is not gyrocal's own CSV names its columns, in which units, and what
// separates them (docs/csv.md): a map from gyrocal's columns to the file's, written
//
//   t=timestamp:ns;gx=scaledGyroX:rad/s;gy=scaledGyroY:rad/s;gz=scaledGyroZ:rad/s
//
// entries separated by ';' (or ',' where nothing else separates them, as on a command line),
// each COLUMN=NAME[:UNIT]. The units: t in s, ms, us or ns; gyro in dps (deg/s), mdps or
// rad/s; accelerometer in g, mg or m/s2; temperature in C; a number instead of a unit
// multiplies the field into gyrocal's unit (raw counts: gx=gyro_x:0.0610 for 61 mdps/LSB). A
// column the map does not name is still read under gyrocal's own name.
#pragma once

#include <array>
#include <optional>
#include <string>

#include "core/base/result.hpp"

namespace gyrocal {

// gyrocal's columns, in the reader's order.
inline constexpr std::array<const char*, 11> kCsvColumnNames = {"t",  "gx", "gy", "gz", "ax",  "ay",
                                                                "az", "mx", "my", "mz", "temp"};

struct MappedColumn {
  std::string name;  // the file's header name
  std::string unit;  // as written ("ns", "rad/s", "0.061"), empty: gyrocal's own unit
  double scale = 1;  // the factor into gyrocal's unit
};

struct ColumnMap {
  std::array<std::optional<MappedColumn>, kCsvColumnNames.size()> columns{};
  char separator = ',';

  bool empty() const;
  // The map as written back, entries by ';' ("" when it maps nothing).
  std::string to_string() const;
  // In words for the notes: "t ← timestamp (ns), gx ← scaledGyroX (rad/s), …".
  std::string description() const;
};

// The map (`text`, empty: none) and a separator: ",", ";", "tab", "space", "|" or their
// names (comma, semicolon, pipe). Errors name the entry and the fix.
Result<ColumnMap> parse_column_map(const std::string& text, const std::string& separator = "");

}  // namespace gyrocal
