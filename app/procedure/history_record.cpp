#include "app/procedure/history_record.hpp"

#include <fmt/format.h>

#include "app/procedure/procedure.hpp"
#include "core/fit/sensor_fits.hpp"
#include "io/session/sensor_inputs.hpp"

namespace gyrocal {

namespace {

const char* gyro_unit(int k) {
  switch (param_block(k)) {
    case ParamBlock::kGain:
      return "";
    case ParamBlock::kAlpha:
      return "rad";
    case ParamBlock::kBias:
      return "°/s";
  }
  return "";
}
const char* accel_unit(int k) {
  return k < 3 ? "" : k < 6 ? "rad" : "g";
}

}  // namespace

HistoryEntry history_entry(const SessionStore& session, const FitReport& fit,
                           const std::string& kind, const std::string& format) {
  const SessionData& d = session.data();
  HistoryEntry e;
  e.kind = kind;
  e.format = format;
  e.session = session.dir();
  e.source = d.source_spec;
  e.plan = d.plan.name;
  e.gyrocal_version = GYROCAL_VERSION;
  e.trustworthy = fit.verdict.accepted;
  if (fit.verdict.accepted) e.sensors_trusted.push_back("gyro");
  const ParamVector theta = fit.params.to_vector();
  for (int k = 0; k < kParamCount; ++k)
    e.parameters.push_back({"gyro", std::string(kParamNames[static_cast<size_t>(k)]), gyro_unit(k),
                            theta[k], fit.std_error[k]});
  if (fit.temperature)
    for (int a = 0; a < 3; ++a)
      e.parameters.push_back({"gyro", fmt::format("bias slope b{}", "xyz"[a]), "°/s/°C",
                              fit.temperature->slope_dps_per_c[a],
                              fit.temperature->slope_std_dps_per_c[a]});

  const SensorInputs inputs = sensor_inputs(d);
  if (const AccelResult accel = calibrate_accelerometer(inputs, d.plan); accel.fit) {
    if (accel.verdict.trustworthy) e.sensors_trusted.push_back("accel");
    const AccelVector v = accel.fit->params.to_vector();
    for (int k = 0; k < kAccelParamCount; ++k)
      e.parameters.push_back({"accel", kAccelParamNames[static_cast<size_t>(k)], accel_unit(k),
                              v[k], accel.fit->std_error[k]});
  }
  if (const MagResult mag = calibrate_magnetometer(inputs, d.plan); mag.fit) {
    if (mag.verdict.trustworthy) e.sensors_trusted.push_back("mag");
    const MagFit& f = *mag.fit;
    // µT from the simulator and from logs; a replay's or a device's readings are in their own.
    const bool microtesla =
        d.source_spec.rfind("sim", 0) == 0 || d.source_spec.rfind("log:", 0) == 0;
    const char* field_unit = microtesla ? "µT" : "the magnetometer's unit";
    for (int a = 0; a < 3; ++a)
      e.parameters.push_back({"mag", fmt::format("hard iron {}", "xyz"[a]), field_unit,
                              f.calibration.hard_iron[a], f.hard_iron_std[a]});
    e.parameters.push_back(
        {"mag", "field", field_unit, f.calibration.field_norm, f.field_norm_std});
    for (int i = 0; i < 3; ++i)
      for (int j = i; j < 3; ++j)
        e.parameters.push_back({"mag", fmt::format("soft iron {}{}", "xyz"[i], "xyz"[j]), "",
                                f.calibration.soft_iron(i, j), f.soft_iron_std(i, j)});
  }
  return e;
}

std::string history_device(const HistoryOptions& options, const SessionStore& session) {
  if (!options.device.empty()) return options.device;
  return session.data().device.value("identity", std::string());
}

std::string record_history(const HistoryOptions& options, HistoryEntry entry,
                           const SessionStore& session) {
  if (options.off) return {};
  entry.device = history_device(options, session);
  if (entry.device.empty())
    return fmt::format(
        "history not recorded: the source ({}) does not say which device it is; "
        "name it with --device NAME",
        session.data().source_spec);
  std::string why;
  const std::string path = history_path(options.path, &why);
  if (path.empty()) return "history not recorded: " + why;
  if (entry.at_utc.empty()) entry.at_utc = utc_now_iso8601();
  auto db = HistoryDb::open(path, true);
  if (!db) return "history not recorded: " + db.error().message;
  auto id = db->add(entry);
  if (!id) return "history not recorded: " + id.error().message;
  return fmt::format("history: calibration #{} of {} recorded in {}{}", *id, entry.device, path,
                     db->opened_version() > 0 && db->opened_version() < HistoryDb::kSchemaVersion
                         ? fmt::format(" (migrated from schema {})", db->opened_version())
                         : "");
}

}  // namespace gyrocal
