// Report descriptors for the HID tests, written item by item from the HID 1.11 item table and
// the HID Sensor usage tables, in the shapes real devices use: a single gyrometer with its
// properties, a sensor hub with a gyro, an accelerometer and a thermometer in three numbered
// reports, and a laptop-hub style gyro whose 32-bit fields carry an unusable logical range.
#pragma once

#include <cstdint>
#include <initializer_list>
#include <vector>

namespace gyrocal::testing {

class DescriptorBuilder {
 public:
  // One short item: `prefix` is the tag and type (size bits zero); the value takes the fewest
  // of 1, 2 or 4 bytes that hold it, or exactly `size` when given.
  DescriptorBuilder& item(uint8_t prefix, int64_t value, int size = 0) {
    if (size == 0)
      size = value >= -128 && value <= 255 ? 1 : value >= -32768 && value <= 65535 ? 2 : 4;
    bytes_.push_back(static_cast<uint8_t>(prefix | (size == 4 ? 3 : size)));
    for (int i = 0; i < size; ++i)
      bytes_.push_back(static_cast<uint8_t>(static_cast<uint64_t>(value) >> (8 * i)));
    return *this;
  }
  DescriptorBuilder& usage_page(int page) { return item(0x04, page); }
  DescriptorBuilder& usage(int id) { return item(0x08, id, id > 0xFF ? 2 : 1); }
  DescriptorBuilder& logical(int64_t lo, int64_t hi, int size = 0) {
    item(0x14, lo, size);
    return item(0x24, hi, size);
  }
  DescriptorBuilder& physical(int64_t lo, int64_t hi) {
    item(0x34, lo);
    return item(0x44, hi);
  }
  DescriptorBuilder& unit_exponent(int nibble) { return item(0x54, nibble); }
  DescriptorBuilder& unit(uint32_t code) {
    return item(0x64, code, code > 0xFFFF ? 4 : code > 0xFF ? 2 : 1);
  }
  DescriptorBuilder& report_size(int bits) { return item(0x74, bits); }
  DescriptorBuilder& report_id(int id) { return item(0x84, id); }
  DescriptorBuilder& report_count(int n) { return item(0x94, n); }
  DescriptorBuilder& input(int flags = 0x02) { return item(0x80, flags); }
  DescriptorBuilder& feature(int flags = 0x02) { return item(0xB0, flags); }
  DescriptorBuilder& collection(int type) { return item(0xA0, type); }
  DescriptorBuilder& end_collection() {
    bytes_.push_back(0xC0);
    return *this;
  }
  // A named-selector property (reporting or power state): the property's usage, a logical
  // collection of its selectors, one array feature field choosing among them.
  DescriptorBuilder& selector_property(int property, std::initializer_list<int> selectors) {
    usage(property)
        .logical(0, static_cast<int64_t>(selectors.size()) - 1)
        .report_size(8)
        .report_count(1);
    collection(2);
    for (int s : selectors) usage(s);
    feature(0x00);
    return end_collection();
  }
  // The properties every sensor collection starts with: reporting state, power state and
  // report interval (ms, 32 bits).
  DescriptorBuilder& sensor_properties() {
    selector_property(0x316, {0x840, 0x841, 0x842, 0x843, 0x844, 0x845});
    selector_property(0x319, {0x850, 0x851, 0x852, 0x853, 0x854, 0x855});
    usage(0x30E).logical(0, 0x7FFFFFFF, 4).report_size(32).report_count(1).unit_exponent(0);
    return feature(0x02);
  }
  // Angular velocity X, Y, Z: 16-bit signed, 0x8000 reserved as the null value.
  DescriptorBuilder& gyro_axes(int exponent_nibble, int bits = 16) {
    const int64_t top = (int64_t{1} << (bits - 1)) - 1;
    for (int axis : {0x457, 0x458, 0x459})
      usage(axis)
          .logical(-top, top)
          .report_size(bits)
          .report_count(1)
          .unit_exponent(exponent_nibble)
          .input();
    return *this;
  }
  std::vector<uint8_t> bytes() const { return bytes_; }

 private:
  std::vector<uint8_t> bytes_;
};

// A gyrometer alone: report 1 carries the feature properties, and the input sensor state,
// event, then X/Y/Z in units of 0.01 °/s (exponent −2).
inline std::vector<uint8_t> gyrometer_descriptor() {
  DescriptorBuilder d;
  d.usage_page(0x20).usage(0x76).collection(1).report_id(1);
  d.sensor_properties();
  d.usage(0x201).logical(0, 6).report_size(8).report_count(1).input();  // sensor state
  d.usage(0x202).logical(0, 5).report_size(8).report_count(1).input();  // sensor event
  d.gyro_axes(0x0E);
  d.end_collection();
  return d.bytes();
}

// A hub: a gyro (report 1, rad/s with exponent −3), an accelerometer (report 2, cm/s²) and an
// environmental thermometer (report 3, kelvin with exponent −2), each in its own collection.
inline std::vector<uint8_t> hub_descriptor() {
  DescriptorBuilder d;
  d.usage_page(0x20).usage(0x01).collection(1);  // sensor collection
  d.usage(0x76).collection(0).report_id(1).sensor_properties();
  d.unit(0xF012);
  d.gyro_axes(0x0D);
  d.unit(0);
  d.end_collection();
  d.usage(0x73).collection(0).report_id(2).sensor_properties();
  d.unit(0xE011);
  for (int axis : {0x453, 0x454, 0x455})
    d.usage(axis).logical(-32767, 32767).report_size(16).report_count(1).unit_exponent(0).input();
  d.unit(0);
  d.end_collection();
  d.usage(0x33).collection(0).report_id(3).sensor_properties();
  d.unit(0x00010001)
      .usage(0x434)
      .logical(0, 65535)
      .report_size(16)
      .report_count(1)
      .unit_exponent(0x0E)
      .input();
  d.unit(0);
  d.end_collection();
  d.end_collection();
  return d.bytes();
}

// As some laptop sensor hubs publish theirs: a physical collection, 32-bit fields whose
// logical maximum is written 0xFFFFFFFF (−1 beside a negative minimum), exponent 0x0E.
inline std::vector<uint8_t> laptop_hub_gyro_descriptor() {
  DescriptorBuilder d;
  d.usage_page(0x20).usage(0x76).collection(0).report_id(2);
  d.sensor_properties();
  d.usage(0x201).logical(0, 6).report_size(8).report_count(1).input();
  for (int axis : {0x457, 0x458, 0x459})
    d.usage(axis)
        .item(0x14, int64_t{0x80010000}, 4)
        .item(0x24, int64_t{0xFFFFFFFF}, 4)
        .report_size(32)
        .report_count(1)
        .unit_exponent(0x0E)
        .input();
  d.end_collection();
  return d.bytes();
}

// A development board's raw HID interface, as Teensy-style firmwares declare it: a vendor
// usage page (0xFFAB, usage 0x0200), 64 opaque input bytes and 64 output bytes, unnumbered.
inline std::vector<uint8_t> raw_hid_descriptor() {
  DescriptorBuilder d;
  d.item(0x04, 0xFFAB, 2).item(0x08, 0x0200, 2).collection(1);
  d.report_size(8).logical(0, 255).report_count(64).usage(0x01).input();
  d.report_count(64).usage(0x02).item(0x90, 0x02);  // output
  d.end_collection();
  return d.bytes();
}

}  // namespace gyrocal::testing
