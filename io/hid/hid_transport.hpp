// The few things gyrocal asks of a HID device, behind an interface so that everything above
// it (the HID source's decoding, sensor switching, draining, stall handling) is tested without
// one; hidapi_device.cpp is the one implementation that talks to hardware.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "core/base/result.hpp"

namespace gyrocal::hid {

class Transport {
 public:
  virtual ~Transport() = default;
  // One input report into `buffer`, with its id byte first when the device numbers its
  // reports; 0 when `timeout_ms` passes without one.
  virtual Result<size_t> read(std::span<uint8_t> buffer, int timeout_ms) = 0;
  // A feature report: buffer[0] holds the report id (0 for unnumbered) on the way in, and the
  // report comes back from buffer[0] on, with its id first. Returns the bytes written.
  virtual Result<size_t> get_feature(std::span<uint8_t> buffer) = 0;
  virtual Status send_feature(std::span<const uint8_t> report) = 0;
  // The report descriptor as the device gave it to the operating system.
  virtual Result<std::vector<uint8_t>> report_descriptor() = 0;
  // "16c0:0486 Teensyduino RawHID (/dev/hidraw3)", for messages.
  virtual std::string name() const = 0;
  // The device's own identity, "VID:PID:SERIAL" (hex ids), where it reports a serial number;
  // empty without one. A calibration history is keyed by it.
  virtual std::string identity() const { return {}; }
};

// One entry of `gyrocal devices`.
struct DeviceInfo {
  std::string path;
  uint16_t vendor_id = 0, product_id = 0;
  std::string manufacturer, product, serial;
  uint16_t usage_page = 0, usage = 0;  // the top-level collection's (0x20: a HID sensor)
  bool accessible = true;              // this user may open it (false: permissions deny it)
};

// Every HID device hidapi sees.
Result<std::vector<DeviceInfo>> list_devices();

// Opens `address`: "VID:PID" or "VID:PID:SERIAL" (hex ids), or a device path ("/dev/hidraw3").
// A denied open says how to install gyrocal's udev rule; a missing device points to
// `gyrocal devices`.
Result<std::unique_ptr<Transport>> open_device(const std::string& address);

// The report descriptor Linux keeps in sysfs for a hidraw node ("/dev/hidraw3"), readable
// without opening the device.
Result<std::vector<uint8_t>> sysfs_report_descriptor(const std::string& hidraw_path);

// The advice for a device this user may not open.
std::string udev_advice();

}  // namespace gyrocal::hid
