// The commands about devices rather than calibrations: `devices` lists what is plugged in,
// `hid describe` and `hid decode` check a HID report descriptor offline (a firmware developer's
// tools before plugging in). docs/devices.md.
#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <string>

namespace gyrocal {

int command_devices(bool json);

// DESCRIPTOR is the binary descriptor (as sysfs gives it) or hex text.
int command_hid_describe(const std::string& descriptor_path);

struct HidDecodeArgs {
  std::string descriptor;  // a report descriptor file, or
  std::string layout;      // a vendor layout file
  std::string reports;     // hex text, one report a line; empty or "-": standard input
  double rate_hz = 100;    // the t column: report index / rate
};
int command_hid_decode(const HidDecodeArgs& args);

// The `devices` and `hid` subcommands; the exit code of the one given lands in `exit_code`.
void add_devices_command(CLI::App& app, int& exit_code);
void add_hid_commands(CLI::App& app, int& exit_code);

}  // namespace gyrocal
