// Vendor layout files: where a raw-HID firmware (a Teensy's or an Arduino's RawHID, which
// declares only opaque vendor bytes) puts its readings, as a table the way libsigrok
// describes wire formats. docs/devices.md gives the format:
//
//   report_id = 1            # the reports' id byte; leave out (or 0) for unnumbered reports
//   [[field]]
//   channel = "gx"           # gx gy gz ax ay az mx my mz temp
//   offset = 0               # byte offset in the report's data, after the id byte
//   type = "i16"             # i8 u8 i16 u16 i32 u32 f32 f64
//   endian = "little"        # or "big"
//   scale = 0.06103515625    # channel unit (°/s, g, °C) per count
//   add = 0                  # optional, after scaling (a temperature's offset)
#pragma once

#include <string>

#include "core/base/result.hpp"
#include "io/hid/hid_layout.hpp"

namespace gyrocal::hid {

// `origin` names the file in errors, which give its line.
Result<Layout> parse_vendor_layout(const std::string& text, const std::string& origin);
Result<Layout> read_vendor_layout(const std::string& path);

}  // namespace gyrocal::hid
