#include "io/sources/source.hpp"

#include "io/sources/hid_source.hpp"
#include "io/sources/log_source.hpp"
#include "io/sources/replay_source.hpp"
#include "io/sources/serial_source.hpp"
#include "io/sources/sim_source.hpp"
#include "io/sources/source_spec.hpp"

namespace gyrocal {

namespace {

Result<std::unique_ptr<Source>> open_sim(const SourceSpec& spec) {
  auto config = sim_config_from_spec(spec);
  if (!config) return config.error();
  // Real-time pacing changes when samples arrive, not what they are: it is not part of the
  // source's identity, so a session captured in real time resumes at full speed and back.
  SourceSpec identity = spec;
  identity.options.erase("realtime");
  identity.options.erase("speed");
  return std::unique_ptr<Source>(std::make_unique<SimSource>(*config, identity.to_string()));
}

}  // namespace

const std::vector<SourceKind>& source_kinds() {
  static const std::vector<SourceKind> kinds = {
      {"sim", "sim[,key=value...]", "the simulated bench (docs/sources.md)", open_sim},
      {"replay", "replay:DIR", "recorded steps, one <step-id>.csv each (docs/csv.md)",
       ReplaySource::open},
      {"log", "log:FILE[,topic=T][,segments=FILE]",
       "one recording of the whole bench: a ULog, ROS bag or MCAP, its steps found in it "
       "(docs/logs.md)",
       LogSource::open},
      {"serial", "serial:PATH[@BAUD][,format=mongoose|csv]",
       "an IMU printing lines on a serial port (docs/devices.md)", SerialSource::open},
      {"hid", "hid:VID:PID[:SERIAL] | hid:PATH[,layout=FILE.toml]",
       "a USB HID sensor, or a raw-HID firmware with a layout file (docs/devices.md)",
       HidSource::open},
  };
  return kinds;
}

std::string source_usage() {
  std::string out;
  for (const SourceKind& k : source_kinds())
    out += (out.empty() ? "" : " | ") + std::string(k.usage);
  return out;
}

Result<std::unique_ptr<Source>> open_source(const std::string& text) {
  auto spec = parse_source_spec(text);
  if (!spec) return spec.error();
  for (const SourceKind& k : source_kinds())
    if (spec->kind == k.kind) return k.open(*spec);
  return bad_input("source '" + text + "': unknown kind '" + spec->kind +
                   "'; this build has: " + source_usage());
}

}  // namespace gyrocal
