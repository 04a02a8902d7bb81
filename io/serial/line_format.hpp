// Line-oriented ASCII formats that IMU firmwares print on a serial port, described by a small
// spec (prefix, separator, field order, scales) and parsed into samples. Two are built in:
//   mongoose  the CKdevices Mongoose AHRS firmware: "!ANG:,roll,pitch,yaw,SEN:,ax,ay,az,gx,
//             gy,gz,mx,my,mz,..." (gyro in °/s; everything before "SEN:" and after mz skipped)
//   csv       "t,gx,gy,gz[,...]" or "gx,gy,gz" in the replay columns' order and units, or in
//             the order an optional header line names them (docs/csv.md's names)
// Pure: text in, samples out (the serial source reads the port and keeps the clock).
#pragma once

#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/base/result.hpp"
#include "core/base/sample.hpp"

namespace gyrocal {

struct LineFormat {
  std::string name;
  std::string prefix;  // lines that do not start with it are skipped (boot messages, menus)
  char separator = ',';
  // The tokens in order: a channel (t gx gy gz ax ay az mx my mz temp), "-" for a token to
  // skip, or a marker ending in ':' ("SEN:") that the tokens are searched for. Empty: taken
  // from a header line or, failing one, from the first line's count (csv).
  std::vector<std::string> fields;
  double gyro_scale = 1;   // °/s per unit printed
  double accel_scale = 1;  // g per unit printed (only its direction is used, any unit will do)
  double time_scale = 1;   // s per unit printed (0.001 for milliseconds)
};

// The built-in formats' names, for messages: "mongoose, csv".
std::string line_format_names();
// A built-in format by name, with options overriding its spec: prefix, separator (comma, space,
// tab, semicolon), fields (names joined by ';'), gyro_scale, accel_scale, time_scale.
// `where` names the source in errors.
Result<LineFormat> line_format(const std::string& name,
                               const std::map<std::string, std::string>& options,
                               const std::string& where);
// The options line_format reads (a source checks the rest are its own).
bool is_line_format_option(const std::string& key);

struct ParsedLine {
  Sample sample;
  bool has_time = false;  // the line carried the device's time
};

class LineParser {
 public:
  explicit LineParser(LineFormat format);
  // One line without its end of line. Nothing for a line to skip (blank, no prefix, a header);
  // an error says what is wrong with the line (the source counts and skips such lines: the
  // first one after connecting is usually cut).
  Result<std::optional<ParsedLine>> parse(std::string_view line);
  // The channels the lines carry, once the field order is known (after the first data line
  // when it comes from a count).
  Channels channels() const { return channels_; }
  bool fields_known() const { return !format_.fields.empty(); }
  const LineFormat& format() const { return format_; }

 private:
  Status set_fields(std::vector<std::string> fields);

  LineFormat format_;
  Channels channels_;
  bool has_time_ = false;
  bool seen_data_ = false;
};

}  // namespace gyrocal
