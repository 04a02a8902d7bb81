#include "app/commands/device_commands.hpp"

#include <fmt/format.h>

#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "app/exit/exit_code.hpp"
#include "io/formats/csv_writer.hpp"
#include "io/formats/json_text.hpp"
#include "io/hid/hex_text.hpp"
#include "io/hid/hid_layout.hpp"
#include "io/hid/hid_transport.hpp"
#include "io/hid/report_descriptor.hpp"
#include "io/hid/vendor_layout.hpp"
#include "io/serial/serial_port.hpp"

namespace gyrocal {

namespace {

Result<hid::ReportDescriptor> load_descriptor(const std::string& path) {
  auto bytes = hid::read_descriptor_file(path);
  if (!bytes) return bytes.error();
  auto parsed = hid::parse_report_descriptor(*bytes);
  if (!parsed) return Error{parsed.error().code, path + ": " + parsed.error().message};
  return parsed;
}

std::string usage_name(uint32_t u) {
  if (hid::usage_page(u) != 0x20)
    return fmt::format("0x{:04X}:{:04X}", hid::usage_page(u), hid::usage_id(u));
  static const std::pair<uint16_t, const char*> names[] = {{0x0076, "gyrometer 3D"},
                                                           {0x0073, "accelerometer 3D"},
                                                           {0x0083, "compass 3D"},
                                                           {0x0033, "environmental temperature"},
                                                           {0x0001, "sensor"},
                                                           {0x0201, "sensor state"},
                                                           {0x0202, "sensor event"},
                                                           {0x030E, "report interval"},
                                                           {0x0316, "reporting state"},
                                                           {0x0319, "power state"},
                                                           {0x0457, "angular velocity X"},
                                                           {0x0458, "angular velocity Y"},
                                                           {0x0459, "angular velocity Z"},
                                                           {0x0453, "acceleration X"},
                                                           {0x0454, "acceleration Y"},
                                                           {0x0455, "acceleration Z"},
                                                           {0x0485, "magnetic flux X"},
                                                           {0x0486, "magnetic flux Y"},
                                                           {0x0487, "magnetic flux Z"},
                                                           {0x0434, "temperature"}};
  for (const auto& [id, name] : names)
    if (hid::usage_id(u) == id) return fmt::format("{} (0x20:{:04X})", name, id);
  return fmt::format("0x20:{:04X}", hid::usage_id(u));
}

}  // namespace

int command_hid_describe(const std::string& path) {
  auto descriptor = load_descriptor(path);
  if (!descriptor) return fail(descriptor.error());
  std::cout << fmt::format("{}: {} fields; {}\n", path, descriptor->fields.size(),
                           descriptor->numbered ? "numbered reports (each starts with its id byte)"
                                                : "unnumbered reports (no id byte)");
  std::cout << "\nevery field (kind, report id, bits, usage, logical range, exponent, unit):\n";
  for (const hid::ReportField& f : descriptor->fields) {
    const std::string what = f.is_constant()    ? "padding"
                             : !f.is_variable() ? fmt::format("selector of {}", f.selectors.size())
                                                : usage_name(f.usage);
    std::cout << fmt::format(
        "  {:<7} id {:<3} bits {:>4}..{:<4} {:<34} {}..{}  exp {}  unit 0x{:X}\n",
        to_string(f.kind), f.report_id, f.bit_offset, f.bit_offset + f.bit_size - 1, what,
        f.logical_min, f.logical_max, f.unit_exponent, f.unit);
  }
  auto layout = hid::sensor_layout(*descriptor);
  if (!layout) {
    std::cout << "\n";
    return fail(Error{layout.error().code, path + ": " + layout.error().message});
  }
  std::cout << "\nwhat gyrocal reads (a HID Sensor device):\n";
  for (const hid::LayoutField& f : layout->fields)
    std::cout << fmt::format("  {:<4} report {} bits {}..{} {} ×{:g}{}  [{}]\n",
                             to_string(f.channel), f.report_id, f.bit_offset,
                             f.bit_offset + f.bit_size - 1, to_string(f.encoding), f.scale,
                             f.offset != 0 ? fmt::format(" {:+g}", f.offset) : "", f.origin);
  for (const auto& s : layout->switches)
    std::cout << fmt::format(
        "  set on open: feature report {} bits {}..{} = {} ({})\n", s.field.report_id,
        s.field.bit_offset, s.field.bit_offset + s.field.bit_size - 1, s.on_value,
        s.field.collections.empty() ? "a sensor property"
                                    : usage_name(s.field.collections.back().usage));
  for (const auto& f : layout->report_intervals)
    std::cout << fmt::format(
        "  report interval: feature report {} bits {}..{}, ms ×10^{} (interval_ms=)\n", f.report_id,
        f.bit_offset, f.bit_offset + f.bit_size - 1, f.unit_exponent);
  const Channels c = layout->channels();
  std::cout << fmt::format(
      "\nchannels: gyro{}{}{}; gyro resolution {:g} °/s, full scale ±{:g} °/s\n",
      c.accel ? ", accel" : "", c.mag ? ", mag" : "", c.temp ? ", temp" : "", layout->lsb_dps(),
      layout->full_scale_dps());
  return kExitOk;
}

int command_hid_decode(const HidDecodeArgs& args) {
  Result<hid::Layout> layout = bad_input("hid decode needs a DESCRIPTOR or --layout FILE");
  if (!args.layout.empty()) {
    layout = hid::read_vendor_layout(args.layout);
  } else if (!args.descriptor.empty()) {
    auto descriptor = load_descriptor(args.descriptor);
    if (!descriptor) return fail(descriptor.error());
    layout = hid::sensor_layout(*descriptor);
    if (!layout)
      return fail(Error{layout.error().code, args.descriptor + ": " + layout.error().message});
  }
  if (!layout) return fail(layout.error());
  if (!(args.rate_hz > 0)) return fail(bad_input("--rate must be positive"));
  const bool from_stdin = args.reports.empty() || args.reports == "-";
  std::ifstream file;
  if (!from_stdin) {
    file.open(args.reports);
    if (!file)
      return fail(bad_input(args.reports + ": cannot be read (hex text, one report a line)"));
  }
  std::istream& in = from_stdin ? std::cin : file;
  const std::string name = from_stdin ? "standard input" : args.reports;
  const Channels channels = layout->channels();
  hid::ReportDecoder decoder(*layout, channels);
  std::cout << fmt::format(
      "# decoded by gyrocal hid decode; t is the report's index / {:g} Hz (--rate)\n",
      args.rate_hz);
  std::cout << sample_csv_header(channels);

  std::string line;
  int64_t line_number = 0, reports = 0, samples = 0;
  while (std::getline(in, line)) {
    ++line_number;
    const std::string where = fmt::format("{} line {}", name, line_number);
    auto bytes = hid::parse_hex_bytes(line, where);
    if (!bytes) return fail(bytes.error());
    if (bytes->empty()) continue;
    auto sample = decoder.decode(*bytes, static_cast<double>(reports++) / args.rate_hz);
    if (!sample) return fail(Error{sample.error().code, where + ": " + sample.error().message});
    if (!*sample) continue;
    char row[kMaxSampleRowBytes];
    std::cout.write(row, write_sample_row(row, **sample, channels) - row);
    ++samples;
  }
  std::cout.flush();
  if (reports > 0 && samples == 0)
    std::cerr << fmt::format("gyrocal: note: {} reports gave no sample (still waiting for: {})\n",
                             reports, decoder.missing());
  return kExitOk;
}

int command_devices(bool json) {
  auto hid_devices = hid::list_devices();
  auto ports = list_serial_ports();
  nlohmann::json out = {{"hid", nlohmann::json::array()}, {"serial", nlohmann::json::array()}};
  bool denied = false;
  if (hid_devices) {
    for (const hid::DeviceInfo& d : *hid_devices) {
      // A device whose descriptor (readable in sysfs without opening it) has a gyro.
      bool gyro = false;
      if (auto bytes = hid::sysfs_report_descriptor(d.path))
        if (auto parsed = hid::parse_report_descriptor(*bytes))
          gyro = hid::sensor_layout(*parsed).ok();
      denied |= !d.accessible;
      out["hid"].push_back(
          {{"source", fmt::format("hid:{:04x}:{:04x}{}", d.vendor_id, d.product_id,
                                  d.serial.empty() ? std::string() : fmt::format(":{}", d.serial))},
           {"path", d.path},
           {"manufacturer", d.manufacturer},
           {"product", d.product},
           {"serial", d.serial},
           {"hid_sensor", d.usage_page == 0x20},
           {"gyro", gyro},
           {"accessible", d.accessible}});
    }
  }
  if (ports) {
    for (const SerialPortInfo& p : *ports) {
      denied |= !p.accessible;
      out["serial"].push_back(
          {{"source", "serial:" + p.path},
           {"description", p.description},
           {"usb", p.usb_vid >= 0 ? fmt::format("{:04x}:{:04x}", p.usb_vid, p.usb_pid) : ""},
           {"manufacturer", p.manufacturer},
           {"product", p.product},
           {"serial", p.serial},
           {"accessible", p.accessible}});
    }
  }
  if (json) {
    std::cout << json_text(out);
  } else {
    std::cout << "HID devices"
              << (hid_devices ? std::string() : fmt::format(" ({})", hid_devices.error().message))
              << ":\n";
    if (out["hid"].empty()) std::cout << "  none\n";
    for (const auto& d : out["hid"])
      std::cout << fmt::format("  {:<24} {} {}  {}{}{}\n", d["source"].get<std::string>(),
                               d["manufacturer"].get<std::string>(),
                               d["product"].get<std::string>(), d["path"].get<std::string>(),
                               d["gyro"].get<bool>()         ? "  [HID sensor with a gyro]"
                               : d["hid_sensor"].get<bool>() ? "  [HID sensor]"
                                                             : "",
                               d["accessible"].get<bool>() ? "" : "  [permission denied]");
    std::cout << "serial ports"
              << (ports ? std::string() : fmt::format(" ({})", ports.error().message)) << ":\n";
    if (out["serial"].empty()) std::cout << "  none\n";
    for (const auto& p : out["serial"])
      std::cout << fmt::format("  {:<24} {}{}{}\n", p["source"].get<std::string>(),
                               p["description"].get<std::string>(),
                               p["usb"].get<std::string>().empty()
                                   ? std::string()
                                   : fmt::format("  (USB {})", p["usb"].get<std::string>()),
                               p["accessible"].get<bool>() ? "" : "  [permission denied]");
    if (denied) std::cout << "\nsome devices deny this user access: " << hid::udev_advice() << "\n";
  }
  std::cout.flush();
  return hid_devices && ports ? kExitOk : kExitFailure;
}

void add_devices_command(CLI::App& app, int& exit_code) {
  auto json = std::make_shared<bool>(false);
  auto* cmd =
      app.add_subcommand("devices", "list the HID devices and serial ports (docs/devices.md)");
  cmd->add_flag("--json", *json, "print JSON");
  cmd->callback([json, &exit_code] { exit_code = command_devices(*json); });
}

void add_hid_commands(CLI::App& app, int& exit_code) {
  auto* hid = app.add_subcommand("hid", "check a HID report descriptor before plugging in");
  hid->require_subcommand(1);
  auto describe_path = std::make_shared<std::string>();
  auto* describe = hid->add_subcommand(
      "describe", "print the fields a report descriptor declares and what gyrocal reads of them");
  describe->add_option("descriptor", *describe_path, "the descriptor: binary or hex text")
      ->required();
  describe->callback(
      [describe_path, &exit_code] { exit_code = command_hid_describe(*describe_path); });
  auto decode = std::make_shared<HidDecodeArgs>();
  auto* decode_cmd = hid->add_subcommand(
      "decode", "decode input reports (hex text, one a line) into replay CSV on standard output");
  decode_cmd->add_option("descriptor", decode->descriptor, "the descriptor: binary or hex text");
  decode_cmd->add_option("reports", decode->reports, "the reports (default: standard input)");
  decode_cmd->add_option("--layout", decode->layout,
                         "a vendor layout file instead of a descriptor");
  decode_cmd->add_option("--rate", decode->rate_hz, "the t column's rate, Hz")
      ->capture_default_str();
  decode_cmd->callback([decode, &exit_code] {
    // With --layout the one positional is the reports file.
    if (!decode->layout.empty() && !decode->descriptor.empty() && decode->reports.empty())
      std::swap(decode->descriptor, decode->reports);
    exit_code = command_hid_decode(*decode);
  });
}

}  // namespace gyrocal
