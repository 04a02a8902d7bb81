// The hidapi implementation of hid::Transport, and device listing. Every hidapi return is
// turned into a Result here (a count, 0 for a timeout, −1 with hid_error's text), so no other
// file sees hidapi's conventions.
#include <fmt/format.h>
#include <hidapi/hidapi.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstring>
#include <cwchar>
#include <filesystem>
#include <mutex>

#include "io/files/atomic_file.hpp"
#include "io/hid/hid_transport.hpp"

namespace gyrocal::hid {

namespace {

std::string narrow(const wchar_t* w) {
  if (!w) return {};
  std::string out;
  for (; *w; ++w) out += *w < 0x80 ? static_cast<char>(*w) : '?';
  return out;
}

std::wstring widen(const std::string& s) {
  return std::wstring(s.begin(), s.end());
}

Status ensure_init() {
  static std::once_flag once;
  static int result = 0;
  std::call_once(once, [] { result = hid_init(); });
  if (result != 0)
    return Error{ErrorCode::kDevice, "hidapi could not start: " + narrow(hid_error(nullptr))};
  return ok_status();
}

// hidapi's convention, in one place: n ≥ 0 is a count, −1 an error whose text hid_error has.
Result<size_t> checked(int n, hid_device* device, const std::string& what) {
  if (n >= 0) return static_cast<size_t>(n);
  const std::string why = narrow(hid_error(device));
  return Error{ErrorCode::kDevice, fmt::format("{} failed: {} (unplugged, or the device reset?)",
                                               what, why.empty() ? "no reason given" : why)};
}

bool accessible(const char* path) {
  return ::access(path, R_OK | W_OK) == 0;
}

}  // namespace

// hidapi 0.14 gives the descriptor itself; with 0.13 (Debian 12) Linux has it in sysfs beside
// the hidraw node that hidapi opened.
Result<std::vector<uint8_t>> sysfs_report_descriptor(const std::string& path) {
  const std::string node = std::filesystem::path(path).filename().string();
  const std::string file = "/sys/class/hidraw/" + node + "/device/report_descriptor";
  const auto content = read_file(file);
  if (!content)
    return Error{ErrorCode::kDevice,
                 fmt::format("{}: the report descriptor cannot be read from {}; give it with "
                             "descriptor=FILE (`gyrocal hid describe` checks one)",
                             path, file)};
  return std::vector<uint8_t>(content->begin(), content->end());
}

namespace {

class HidapiDevice final : public Transport {
 public:
  HidapiDevice(hid_device* device, std::string path, std::string name)
      : device_(device), path_(std::move(path)), name_(std::move(name)) {}
  ~HidapiDevice() override { hid_close(device_); }

  Result<size_t> read(std::span<uint8_t> buffer, int timeout_ms) override {
    return checked(hid_read_timeout(device_, buffer.data(), buffer.size(), timeout_ms), device_,
                   "reading " + name_);
  }
  Result<size_t> get_feature(std::span<uint8_t> buffer) override {
    return checked(hid_get_feature_report(device_, buffer.data(), buffer.size()), device_,
                   fmt::format("getting feature report {} of {}", buffer[0], name_));
  }
  Status send_feature(std::span<const uint8_t> report) override {
    auto sent = checked(hid_send_feature_report(device_, report.data(), report.size()), device_,
                        fmt::format("setting feature report {} of {}", report[0], name_));
    if (!sent) return sent.error();
    return ok_status();
  }
  Result<std::vector<uint8_t>> report_descriptor() override {
#if HID_API_VERSION >= HID_API_MAKE_VERSION(0, 14, 0)
    std::vector<uint8_t> bytes(HID_API_MAX_REPORT_DESCRIPTOR_SIZE);
    auto n = checked(hid_get_report_descriptor(device_, bytes.data(), bytes.size()), device_,
                     "reading the report descriptor of " + name_);
    if (!n) return n.error();
    bytes.resize(*n);
    return bytes;
#else
    return sysfs_report_descriptor(path_);
#endif
  }
  std::string name() const override {
    return name_;
  }
  std::string identity() const override {
    const hid_device_info* info = hid_get_device_info(device_);  // owned by the device
    if (!info || !info->serial_number || !*info->serial_number) return {};
    return fmt::format("{:04x}:{:04x}:{}", info->vendor_id, info->product_id,
                       narrow(info->serial_number));
  }

 private:
  hid_device* device_;
  std::string path_, name_;
};

Result<uint16_t> hex_id(const std::string& text, const std::string& address) {
  unsigned value = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), value, 16);
  if (ec != std::errc() || end != text.data() + text.size() || text.empty() || value > 0xFFFF)
    return bad_input(
        fmt::format("hid:{}: '{}' is not a 4-digit hex id; write hid:VID:PID[:SERIAL] "
                    "(hid:16c0:0486) or hid:PATH (hid:/dev/hidraw3)",
                    address, text));
  return static_cast<uint16_t>(value);
}

}  // namespace

std::string udev_advice() {
  return "install gyrocal's udev rule and replug the device: sudo cp data/udev/70-gyrocal.rules "
         "/etc/udev/rules.d/ && sudo udevadm control --reload-rules (docs/devices.md)";
}

Result<std::vector<DeviceInfo>> list_devices() {
  Status started = ensure_init();
  if (!started) return started.error();
  std::vector<DeviceInfo> out;
  hid_device_info* all = hid_enumerate(0, 0);
  for (const hid_device_info* d = all; d; d = d->next) {
    DeviceInfo info;
    info.path = d->path ? d->path : "";
    info.vendor_id = d->vendor_id;
    info.product_id = d->product_id;
    info.manufacturer = narrow(d->manufacturer_string);
    info.product = narrow(d->product_string);
    info.serial = narrow(d->serial_number);
    info.usage_page = d->usage_page;
    info.usage = d->usage;
    info.accessible = d->path && accessible(d->path);
    out.push_back(std::move(info));
  }
  hid_free_enumeration(all);
  return out;
}

Result<std::unique_ptr<Transport>> open_device(const std::string& address) {
  GYROCAL_TRY(ensure_init());
  std::string path = address;
  std::string label = address;
  if (address.empty() || address[0] != '/') {
    // VID:PID[:SERIAL]: found through the enumeration, then opened by its path (which also
    // names its sysfs descriptor).
    const size_t c1 = address.find(':');
    if (c1 == std::string::npos)
      return bad_input(
          fmt::format("hid:{}: write hid:VID:PID[:SERIAL] (hid:16c0:0486) or hid:PATH", address));
    const size_t c2 = address.find(':', c1 + 1);
    auto vid = hex_id(address.substr(0, c1), address);
    if (!vid) return vid.error();
    auto pid = hex_id(
        address.substr(c1 + 1, c2 == std::string::npos ? std::string::npos : c2 - c1 - 1), address);
    if (!pid) return pid.error();
    const std::string serial = c2 == std::string::npos ? "" : address.substr(c2 + 1);
    hid_device_info* all = hid_enumerate(*vid, *pid);
    path.clear();
    for (const hid_device_info* d = all; d && path.empty(); d = d->next)
      if (d->path &&
          (serial.empty() || widen(serial) == (d->serial_number ? d->serial_number : L"")))
        path = d->path;
    std::string product = all ? narrow(all->product_string) : "";
    hid_free_enumeration(all);
    if (path.empty())
      return Error{ErrorCode::kDevice,
                   fmt::format("hid:{}: no such device is plugged in{}; `gyrocal devices` lists "
                               "the HID devices this machine sees",
                               address, serial.empty() ? "" : " with serial " + serial)};
    label = fmt::format("{}{} ({})", address, product.empty() ? "" : " " + product, path);
  }
  hid_device* device = hid_open_path(path.c_str());
  if (!device) {
    if (std::filesystem::exists(path) && !accessible(path.c_str()))
      return Error{ErrorCode::kDevice, fmt::format("hid:{}: permission denied on {}; {}", address,
                                                   path, udev_advice())};
    return Error{ErrorCode::kDevice, fmt::format("hid:{}: cannot open {}: {}", address, path,
                                                 narrow(hid_error(nullptr)))};
  }
  return std::unique_ptr<Transport>(std::make_unique<HidapiDevice>(device, path, label));
}

}  // namespace gyrocal::hid
