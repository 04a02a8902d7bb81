// Where a device's readings are in its HID reports, and how they become a Sample. A layout
// comes from the report descriptor of a device that follows the HID Sensor usage tables
// (sensor_layout) or from a vendor layout file (vendor_layout.hpp); one decoder reads both.
// Pure: bytes in, samples out.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/base/result.hpp"
#include "core/base/sample.hpp"
#include "io/hid/report_descriptor.hpp"

namespace gyrocal::hid {

// The Sample's values a field can fill, in the replay CSV's names.
enum class Channel { kGx, kGy, kGz, kAx, kAy, kAz, kMx, kMy, kMz, kTemp };
constexpr int kChannelCount = 10;
const char* to_string(Channel channel);
std::optional<Channel> channel_named(const std::string& name);

enum class Encoding { kSigned, kUnsigned, kFloat32, kFloat64 };
const char* to_string(Encoding encoding);

struct LayoutField {
  Channel channel = Channel::kGx;
  uint8_t report_id = 0;
  uint32_t bit_offset = 0, bit_size = 16;
  Encoding encoding = Encoding::kSigned;
  bool big_endian = false;       // integers and floats in whole bytes only
  double scale = 1, offset = 0;  // channel value = raw · scale + offset (°/s, g, °C)
  // Integer values outside this range are "no reading" (HID's null values), when the
  // descriptor's range is usable.
  std::optional<std::pair<int64_t, int64_t>> valid;
  std::string origin;  // where the field came from, for `hid describe`
};

struct Layout {
  bool numbered = false;  // reports start with their id byte
  std::vector<LayoutField> fields;
  // The least data length (without the id byte) of every report that carries fields.
  std::map<uint8_t, size_t> data_bytes;
  // Properties a sensor's feature reports let the host set (sensor_layout only), one of each
  // per sensor of a hub: the report interval, and the reporting and power states that must be
  // "all events" and "full power" before a sensor sends anything.
  struct Switch {
    ReportField field;
    int64_t on_value = 0;
  };
  std::vector<ReportField> report_intervals;
  std::vector<Switch> switches;

  Channels channels() const;
  // The gyro's largest magnitude and its step, from the fields' ranges (0 when unknown).
  double full_scale_dps() const;
  double lsb_dps() const;
};

// The sensor fields of a HID Sensor device (usage page 0x20): angular velocity X/Y/Z
// (0x457–0x459) are required; acceleration (0x453–0x455), magnetic flux (0x485–0x487) and
// temperature (0x434) are used when present. The unit exponent scales each; a field with no
// unit is in its usage's default (°/s, g, °C), and rad/s, cm/s², K and °F are converted.
Result<Layout> sensor_layout(const ReportDescriptor& descriptor);

// The value of one field in a report's data (after the id byte); nullopt for a null value.
std::optional<double> field_value(const LayoutField& field, std::span<const uint8_t> data);

// Decodes reports in arrival order. A report updates the channels it carries; one that carries
// the gyro gives a sample, once every channel in `wanted` has been seen (the others keep their
// latest values between their own reports).
class ReportDecoder {
 public:
  ReportDecoder(Layout layout, Channels wanted);
  // `report` as read from the device: with its id byte first when the layout is numbered.
  // Reports of other ids are ignored; a short report is an error naming its id and lengths.
  Result<std::optional<Sample>> decode(std::span<const uint8_t> report, double t_s);
  const Layout& layout() const { return layout_; }
  // The wanted channels not seen yet ("accel, temp"), for a message while waiting.
  std::string missing() const;
  // Channels seen at least once so far.
  Channels seen() const;

 private:
  Layout layout_;
  Channels wanted_;
  std::array<double, kChannelCount> value_{};
  std::array<bool, kChannelCount> seen_{};
};

}  // namespace gyrocal::hid
