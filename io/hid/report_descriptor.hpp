// USB HID report descriptors (Device Class Definition for HID 1.11, §6.2.2): the item stream
// parsed into the fields of every input, output and feature report, with the global state
// (usage page, logical and physical range, unit and exponent, size, count, report id) and the
// local usages that apply to each. A pure function of bytes; hid_layout.hpp picks the sensor
// fields out of it.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/base/result.hpp"

namespace gyrocal::hid {

enum class ReportKind { kInput, kOutput, kFeature };
const char* to_string(ReportKind kind);

// A usage with its page: page << 16 | id.
constexpr uint32_t usage(uint16_t page, uint16_t id) {
  return uint32_t{page} << 16 | id;
}
constexpr uint16_t usage_page(uint32_t u) {
  return static_cast<uint16_t>(u >> 16);
}
constexpr uint16_t usage_id(uint32_t u) {
  return static_cast<uint16_t>(u & 0xFFFF);
}

struct Collection {
  uint8_t type = 0;  // 0 physical, 1 application, 2 logical, ...
  uint32_t usage = 0;
};

// One value in a report (a main item of count N gives N of them).
struct ReportField {
  ReportKind kind = ReportKind::kInput;
  uint8_t report_id = 0;    // 0 when the device does not number its reports
  uint32_t usage = 0;       // 0 for padding and for array (selector) fields
  uint32_t bit_offset = 0;  // from the first data byte (after the report id, when numbered)
  uint32_t bit_size = 0;
  int64_t logical_min = 0, logical_max = 0;
  // Present when the descriptor gives a physical range different from the logical one.
  std::optional<std::pair<int64_t, int64_t>> physical;
  int unit_exponent = 0;  // the power of ten a logical value is scaled by
  uint32_t unit = 0;      // the HID unit code (0: none, the usage's default)
  uint32_t flags = 0;     // the main item's data: bit 0 constant, bit 1 variable, bit 2 relative
  // Array fields: the usages a value selects among (value − logical_min indexes them).
  std::vector<uint32_t> selectors;
  std::vector<Collection> collections;  // enclosing ones, outermost first
  // Byte offset of the main item in the descriptor (for messages).
  size_t item_offset = 0;

  bool is_constant() const { return flags & 1; }
  bool is_variable() const { return flags & 2; }
  bool is_signed() const { return logical_min < 0; }
};

struct ReportDescriptor {
  std::vector<ReportField> fields;
  bool numbered = false;  // a Report ID item appears: every report starts with its id byte
  // Length in bytes of a report's data (without its id byte).
  size_t data_bytes(ReportKind kind, uint8_t report_id) const;
};

// Errors name the byte offset of the item at fault and what was wrong with it.
Result<ReportDescriptor> parse_report_descriptor(std::span<const uint8_t> bytes);

// The signed value of a field's bits in a report's data (little-endian, as HID is).
int64_t extract_bits(std::span<const uint8_t> data, uint32_t bit_offset, uint32_t bit_size,
                     bool is_signed);
// Writes `value`'s low bits into the field (a feature report being set).
void insert_bits(std::span<uint8_t> data, uint32_t bit_offset, uint32_t bit_size, int64_t value);

}  // namespace gyrocal::hid
