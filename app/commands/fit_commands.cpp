#include "app/commands/fit_commands.hpp"

#include <fmt/format.h>

#include <climits>
#include <cstdint>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/commands/fit_output.hpp"
#include "app/commands/history_command.hpp"
#include "app/exit/exit_code.hpp"
#include "app/procedure/export.hpp"
#include "app/procedure/history_record.hpp"
#include "app/procedure/procedure.hpp"
#include "app/procedure/target_export.hpp"
#include "io/files/atomic_file.hpp"
#include "io/session/fit_record.hpp"

namespace gyrocal {

namespace {

struct FitArgs {
  std::string session_dir;
  FitChoice fit;
  bool json = false;
};

int command_fit(const FitArgs& args) {
  auto session = SessionStore::open(args.session_dir);
  if (!session) return fail_fit(session.error(), nullptr, args.json);
  auto report = fit_session(*session, args.fit.fit_method(), args.fit.fit_loss());
  if (!report) return fail_fit(report.error(), &session->data(), args.json);
  return print_fit(*report, session->data(), args.json);
}

struct ExportArgs {
  std::string session_dir;
  std::string format = "json";
  std::string output;
  bool force = false;
  std::string device_id;             // px4: N, or gyro=N,accel=N,mag=N
  std::vector<std::string> sensors;  // the other tools' formats: which sensors
  int instance = 0;
  int vehicle_id = 1;
  std::string noise_log, topic;  // openvins: a still record for the noise figures
  std::string mag_unit;          // the magnetometer readings' unit
  HistoryOptions history;
};

// Every export goes into the device's history, as what was handed out.
void record_export(const ExportArgs& args, const SessionStore& session, const FitReport& fit) {
  const std::string note =
      record_history(args.history, history_entry(session, fit, "export", args.format), session);
  if (!note.empty()) std::cerr << "gyrocal: note: " << note << "\n";
}

// `--device-id`: one id for every sensor, or each its own (gyro=N,accel=N,mag=N). PX4's ids are
// unsigned 32-bit numbers stored in int32 parameters: the bits are kept.
Status parse_device_ids(const std::string& text, Px4Options& px4) {
  if (text.empty()) return ok_status();
  const auto number = [&](const std::string& v) -> Result<int32_t> {
    try {
      size_t used = 0;
      const long long n = std::stoll(v, &used, 0);
      if (used == v.size() && n >= INT32_MIN && n <= static_cast<long long>(UINT32_MAX))
        return static_cast<int32_t>(static_cast<uint32_t>(n));
    } catch (const std::exception&) {
    }
    return bad_input("--device-id: '" + v + "' is not a device id (a number, as PX4 lists it)");
  };
  if (text.find('=') == std::string::npos) {
    auto id = number(text);
    if (!id) return id.error();
    px4.gyro_id = px4.accel_id = px4.mag_id = *id;
    return ok_status();
  }
  size_t at = 0;
  while (at <= text.size()) {
    const size_t comma = std::min(text.find(',', at), text.size());
    const std::string item = text.substr(at, comma - at);
    const size_t eq = item.find('=');
    if (eq == std::string::npos)
      return bad_input("--device-id: '" + item + "' is not SENSOR=ID (gyro, accel, mag)");
    auto id = number(item.substr(eq + 1));
    if (!id) return id.error();
    const std::string sensor = item.substr(0, eq);
    if (sensor == "gyro")
      px4.gyro_id = *id;
    else if (sensor == "accel")
      px4.accel_id = *id;
    else if (sensor == "mag")
      px4.mag_id = *id;
    else
      return bad_input("--device-id: '" + sensor + "' is not a sensor (gyro, accel, mag)");
    at = comma + 1;
  }
  return ok_status();
}

int write_output(const ExportArgs& args, const std::string& text) {
  if (args.output.empty() || args.output == "-") {
    std::cout << text;
    return kExitOk;
  }
  Status written = write_file_atomic(args.output, text);
  if (!written) return fail(written.error());
  std::cerr << "wrote " << args.output << "\n";
  return kExitOk;
}

// A production fixture must not flash what a verdict refused: nothing is written unless asked
// for by name (--force), and then the file says so. `what` is what is not trustworthy and why,
// `fix` how to do without it; the exit code when nothing may be written.
std::optional<int> refuse_untrustworthy(const ExportArgs& args, const std::string& what,
                                        const std::string& fix) {
  if (!args.force) {
    std::cerr << "gyrocal: error: " << what << "\nnothing written: " << fix
              << ", or export it anyway with --force\n";
    return kExitUntrustworthy;
  }
  std::cerr << "gyrocal: warning: " << what << "\nexported anyway (--force); the file says so\n";
  return std::nullopt;
}

std::string plan_check_fix(const ExportArgs& args) {
  return "fix the plan (gyrocal plan check --session " + args.session_dir + ")";
}

// Another tool's file: every sensor it carries trustworthy, or --force and the file says so;
// what the target cannot hold on stderr as in the file.
int export_to_target(const ExportArgs& args, const SessionStore& session, const FitReport& fit) {
  TargetExportOptions options;
  options.format = args.format;
  options.sensors = args.sensors;
  options.instance = args.instance;
  options.px4.instance = args.instance;
  options.px4.vehicle_id = args.vehicle_id;
  options.mag_unit = args.mag_unit;
  if (Status ids = parse_device_ids(args.device_id, options.px4); !ids) return fail(ids.error());
  std::vector<StaticStepNoise> noise;
  if (!args.noise_log.empty()) {  // the filter's noise figures from a still record of its own
    NoiseSelection selection;
    selection.topic = args.topic;
    auto gyro =
        analyse_noise_file(args.noise_log, {}, "octave", true, NoiseSensor::kGyro, selection);
    if (!gyro) return fail(gyro.error());
    StaticStepNoise still{args.noise_log, std::move(*gyro), std::nullopt};
    if (still.report.has_accel) {
      auto accel =
          analyse_noise_file(args.noise_log, {}, "octave", true, NoiseSensor::kAccel, selection);
      if (!accel) return fail(accel.error());
      still.accel = std::move(*accel);
    }
    noise.push_back(std::move(still));
  } else if (args.format == "openvins") {  // the session's still steps analysed
    auto analysed = analyse_static_steps(session);
    if (!analysed) return fail(analysed.error());
    noise = std::move(*analysed);
  }
  auto calibration = target_calibration(session, fit, noise, args.sensors, args.mag_unit,
                                        format_holds_mag(args.format));
  if (!calibration) return fail(calibration.error());
  if (const std::vector<std::string> untrusted = untrustworthy_sensors(*calibration);
      !untrusted.empty()) {
    std::string why;
    for (const std::string& u : untrusted) why += "\n  - " + u;
    if (auto code = refuse_untrustworthy(
            args, "session " + args.session_dir + " has sensors that are not trustworthy:" + why,
            "leave them out (--sensors), " + plan_check_fix(args)))
      return *code;
  }
  auto file = render_target(*calibration, options);
  if (!file) return fail(file.error());
  for (const std::string& note : file->notes) std::cerr << "gyrocal: note: " << note << "\n";
  const int code = write_output(args, file->text);
  if (code == kExitOk) record_export(args, session, fit);
  return code;
}

int command_export(const ExportArgs& args) {
  auto session = SessionStore::open(args.session_dir);
  if (!session) return fail(session.error());
  auto fit = stored_fit(*session);
  if (!fit) return fail(fit.error());
  if (is_target_format(args.format)) return export_to_target(args, *session, *fit);
  // The header says so too: GYROCAL_TRUSTWORTHY 0, and the verdict.
  if (!fit->verdict.accepted) {
    std::string why;
    for (const std::string& r : fit->verdict.reasons) why += "\n  - " + r;
    if (auto code =
            refuse_untrustworthy(args,
                                 fmt::format("the fit of session {} is {}:{}", args.session_dir,
                                             to_string(fit->verdict.status), why),
                                 plan_check_fix(args)))
      return *code;
  }
  auto text = export_text(*session, args.format);
  if (!text) return fail(text.error());
  const int code = write_output(args, *text);
  if (code == kExitOk) record_export(args, *session, *fit);
  return code;
}

}  // namespace

void add_fit_command(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<FitArgs>();
  auto* cmd = app.add_subcommand("fit", "fit a session's captured steps again");
  cmd->add_option("--session", args->session_dir, "session directory")->required();
  cmd->add_flag("--json", args->json, "print the fit as JSON");
  add_fit_options(cmd, args->fit);
  cmd->callback([args, &exit_code] { exit_code = command_fit(*args); });
}

void add_export_command(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<ExportArgs>();
  auto* cmd =
      app.add_subcommand("export",
                         "write a session's calibration: gyrocal's JSON, a C header, or the "
                         "parameters of PX4, ArduPilot, OpenVINS or imucal (docs/export.md)");
  cmd->add_option("--session", args->session_dir, "session directory")->required();
  cmd->add_option("--format", args->format, "json, header, px4, ardupilot, openvins or imucal")
      ->check(CLI::IsMember({"json", "header", "px4", "ardupilot", "openvins", "imucal"}))
      ->capture_default_str();
  cmd->add_option("--device-id", args->device_id,
                  "px4: the sensors' DEVICE_IDs, one for all or gyro=N,accel=N,mag=N");
  cmd->add_option("--sensors", args->sensors,
                  "px4, ardupilot, openvins, imucal: the sensors to export (gyro, accel, mag; "
                  "default: every one the session calibrated)")
      ->delimiter(',');
  cmd->add_option("--instance", args->instance,
                  "px4, ardupilot: the sensor instance (CAL_GYRO0, INS_GYROFFS: 0)")
      ->capture_default_str();
  cmd->add_option("--mag-unit", args->mag_unit,
                  "px4, ardupilot: the magnetometer readings' unit (uT, nT, mG, gauss, T; "
                  "default uT, the simulator's and the logs')");
  cmd->add_option("--noise-log", args->noise_log,
                  "openvins: a still record (CSV or log, as `noise` reads) for the noise "
                  "figures, where the session has no still step of 60 s");
  cmd->add_option("--topic", args->topic, "the --noise-log's topic, for a log with several");
  add_history_options(cmd, args->history);
  cmd->add_option("--vehicle-id", args->vehicle_id,
                  "px4: the vehicle (MAVLink system) id QGC loads the file onto")
      ->capture_default_str();
  cmd->add_option("-o,--output", args->output, "output file (default: standard output)");
  cmd->add_flag("--force", args->force,
                "export a fit that is not trustworthy (exit 3 otherwise); the file says so");
  cmd->callback([args, &exit_code] { exit_code = command_export(*args); });
}

}  // namespace gyrocal
