// Fuzz targets of HID: report descriptors, input reports decoded with a descriptor's layout
// and with a vendor layout file, and the hex text both are written in.
#include <vector>

#include "io/hid/hex_text.hpp"
#include "io/hid/hid_layout.hpp"
#include "io/hid/report_descriptor.hpp"
#include "io/hid/vendor_layout.hpp"
#include "tests/fuzz/fuzz_targets.hpp"

namespace gyrocal::fuzz {

namespace {
// Every report of `reports` (length-prefixed: one byte of length, then the report) decoded.
void decode_all(const hid::Layout& layout, std::span<const uint8_t> reports) {
  hid::ReportDecoder decoder(layout, layout.channels());
  double t = 0;
  while (!reports.empty()) {
    const size_t n = std::min<size_t>(reports[0], reports.size() - 1);
    (void)decoder.decode(reports.subspan(1, n), t);
    t += 0.01;
    reports = reports.subspan(1 + n);
  }
  (void)decoder.missing();
}
}  // namespace

// A report descriptor: parsed, and the HID Sensor layout read from it.
int hid_descriptor(const uint8_t* data, size_t size) {
  auto descriptor = hid::parse_report_descriptor({data, size});
  if (!descriptor) return 0;
  auto layout = hid::sensor_layout(*descriptor);
  if (!layout) return 0;
  (void)layout->full_scale_dps();
  (void)layout->lsb_dps();
  return 0;
}

// A descriptor (its length in the first two bytes) and the reports that follow it.
int hid_reports(const uint8_t* data, size_t size) {
  if (size < 2) return 0;
  const size_t length = std::min<size_t>(size - 2, data[0] | (data[1] << 8));
  auto descriptor = hid::parse_report_descriptor({data + 2, length});
  if (!descriptor) return 0;
  auto layout = hid::sensor_layout(*descriptor);
  if (!layout) return 0;
  decode_all(*layout, {data + 2 + length, size - 2 - length});
  return 0;
}

// A vendor layout file, then "\n--\n", then the reports as bytes (length-prefixed).
int vendor_layout(const uint8_t* data, size_t size) {
  const Parts parts = split_parts(text_of(data, size));
  auto layout = hid::parse_vendor_layout(std::string(parts.first), "fuzz.toml");
  if (!layout) return 0;
  decode_all(*layout, {reinterpret_cast<const uint8_t*>(parts.second.data()), parts.second.size()});
  return 0;
}

// Hex text, as `hid describe` and `hid decode` read descriptors and reports.
int hex_text(const uint8_t* data, size_t size) {
  const std::string text(text_of(data, size));
  (void)hid::parse_hex_bytes(text, "fuzz");
  (void)hid::descriptor_bytes(text, "fuzz.hex");
  return 0;
}

}  // namespace gyrocal::fuzz
