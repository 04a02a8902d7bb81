#include "app/commands/history_command.hpp"

#include <fmt/format.h>

#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "app/exit/exit_code.hpp"
#include "app/procedure/history_changes.hpp"
#include "core/base/text.hpp"
#include "io/formats/json_text.hpp"

namespace gyrocal {

namespace {

struct HistoryArgs {
  std::string device;
  std::string path;
  bool json = false;
};

nlohmann::json entry_json(const HistoryEntry& e) {
  nlohmann::json params = nlohmann::json::array();
  for (const HistoryParameter& p : e.parameters)
    params.push_back({{"sensor", p.sensor},
                      {"name", p.name},
                      {"unit", p.unit},
                      {"value", p.value},
                      {"std", p.std}});
  return {{"id", e.id},
          {"at_utc", e.at_utc},
          {"kind", e.kind},
          {"format", e.format},
          {"session", e.session},
          {"source", e.source},
          {"plan", e.plan},
          {"gyrocal_version", e.gyrocal_version},
          {"trustworthy", e.trustworthy},
          {"sensors_trusted", e.sensors_trusted},
          {"parameters", params}};
}

nlohmann::json changes_json(const CalibrationChanges& c) {
  nlohmann::json list = nlohmann::json::array();
  for (const ChangedParameter& p : c.parameters)
    list.push_back({{"sensor", p.sensor},
                    {"name", p.name},
                    {"unit", p.unit},
                    {"delta", p.change.delta},
                    {"std", p.change.std},
                    {"z", p.change.z},
                    {"moved", p.change.moved}});
  return {{"since_id", c.before_id},      {"since", c.before_utc},
          {"threshold_z", c.threshold_z}, {"family_alpha", kHistoryFamilyAlpha},
          {"moved", c.moved_count()},     {"parameters", list}};
}

int list_devices(HistoryDb& db, const HistoryArgs& args) {
  auto devices = db.devices();
  if (!devices) return fail(devices.error(), args.json);
  if (args.json) {
    nlohmann::json list = nlohmann::json::array();
    for (const HistoryDevice& d : *devices)
      list.push_back({{"device", d.device},
                      {"calibrations", d.calibrations},
                      {"first_utc", d.first_utc},
                      {"last_utc", d.last_utc}});
    std::cout << json_text({{"history", db.path()}, {"devices", list}});
    return kExitOk;
  }
  std::cout << fmt::format("{}: {} device(s)\n", db.path(), devices->size());
  for (const HistoryDevice& d : *devices)
    std::cout << fmt::format("  {}  {} calibration(s), {} … {}\n", d.device, d.calibrations,
                             d.first_utc, d.last_utc);
  if (!devices->empty()) std::cout << "gyrocal history DEVICE shows one device's calibrations\n";
  return kExitOk;
}

int show_device(HistoryDb& db, const HistoryArgs& args) {
  auto entries = db.entries(args.device);
  if (!entries) return fail(entries.error(), args.json);
  if (entries->empty()) {
    auto devices = db.devices();
    std::vector<std::string> names;
    if (devices)
      for (const HistoryDevice& d : *devices) names.push_back(d.device);
    return fail(bad_input(fmt::format("{}: no calibration of device '{}'{}", db.path(), args.device,
                                      names.empty() ? "" : "; its devices: " + joined(names))),
                args.json);
  }
  if (args.json) {
    nlohmann::json list = nlohmann::json::array();
    for (size_t i = 0; i < entries->size(); ++i) {
      nlohmann::json j = entry_json((*entries)[i]);
      if (i > 0) j["change"] = changes_json(changes_between((*entries)[i - 1], (*entries)[i]));
      list.push_back(j);
    }
    std::cout << json_text(
        {{"history", db.path()}, {"device", args.device}, {"calibrations", list}});
    return kExitOk;
  }
  std::cout << history_text(args.device, *entries);
  return kExitOk;
}

int command_history(const HistoryArgs& args) {
  std::string why;
  const std::string path = history_path(args.path, &why);
  if (path.empty()) return fail(bad_input("no calibration history: " + why), args.json);
  auto db = HistoryDb::open(path, false);
  if (!db) return fail(db.error(), args.json);
  return args.device.empty() ? list_devices(*db, args) : show_device(*db, args);
}

}  // namespace

void add_history_options(CLI::App* cmd, HistoryOptions& options) {
  cmd->add_option("--history", options.path,
                  "the calibration history (default ~/.local/share/gyrocal/history.sqlite; "
                  "docs/history.md)");
  cmd->add_flag("--no-history", options.off, "record nothing in the calibration history");
  cmd->add_option("--device", options.device,
                  "the device's name in the history (default: its serial number; a log or a "
                  "replay needs one)");
}

void add_history_command(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<HistoryArgs>();
  auto* cmd = app.add_subcommand(
      "history", "a device's calibrations and what changed between them (docs/history.md)");
  cmd->add_option("device", args->device, "the device (none: every device the history holds)");
  cmd->add_option("--history", args->path,
                  "the calibration history (default ~/.local/share/gyrocal/history.sqlite)");
  cmd->add_flag("--json", args->json, "print it as JSON");
  cmd->callback([args, &exit_code] { exit_code = command_history(*args); });
}

}  // namespace gyrocal
