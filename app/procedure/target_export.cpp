#include "app/procedure/target_export.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <optional>

#include "app/procedure/procedure.hpp"
#include "core/base/temperature_span.hpp"
#include "core/base/units.hpp"
#include "core/fit/sensor_fits.hpp"
#include "io/export/ardupilot_params.hpp"
#include "io/export/imucal_json.hpp"
#include "io/export/noise_export.hpp"
#include "io/export/openvins_yaml.hpp"
#include "io/session/sensor_inputs.hpp"

namespace gyrocal {

namespace {

constexpr const char* kTargetFormats[] = {"px4", "ardupilot", "openvins", "imucal"};

SensorTrust trust_of(const SensorVerdict& v) {
  return {v.trustworthy, v.reasons};
}

bool wanted(const std::vector<std::string>& sensors, const char* name) {
  return sensors.empty() || std::find(sensors.begin(), sensors.end(), name) != sensors.end();
}

// The span of the fitted steps' mean temperatures, 0 where a step has none.
double gyro_temp_span_c(const SessionData& d) {
  TemperatureSpan span;
  for (const StepRecord& s : d.steps) {
    if (s.status != StepStatus::kDone) continue;
    if (!s.capture.temp_mean_c) return 0;
    span.add(*s.capture.temp_mean_c);
  }
  return span.span_c();
}

}  // namespace

bool format_holds_mag(const std::string& format) {
  return format == "px4" || format == "ardupilot";
}

bool is_target_format(const std::string& format) {
  return std::find(std::begin(kTargetFormats), std::end(kTargetFormats), format) !=
         std::end(kTargetFormats);
}

namespace {
// µT per unit of the magnetometer's readings.
std::optional<double> microtesla_per(const std::string& unit) {
  if (unit.empty() || unit == "uT" || unit == "µT") return 1.0;
  if (unit == "nT") return 1e-3;
  if (unit == "mG") return 0.1;
  if (unit == "gauss" || unit == "G") return 100.0;
  if (unit == "T") return 1e6;
  return std::nullopt;
}
// The Earth's field at its surface, with room for a bench's local disturbance.
constexpr double kEarthFieldMinUt = 20, kEarthFieldMaxUt = 70;
}  // namespace

Result<TargetCalibration> target_calibration(const SessionStore& session, const FitReport& fit,
                                             const std::vector<StaticStepNoise>& noise,
                                             const std::vector<std::string>& sensors,
                                             const std::string& mag_unit, bool with_mag) {
  const std::optional<double> to_ut = microtesla_per(mag_unit);
  if (!to_ut)
    return bad_input("--mag-unit " + mag_unit + ": not a unit of a field (uT, nT, mG, gauss, T)");
  for (const std::string& s : sensors)
    if (s != "gyro" && s != "accel" && s != "mag")
      return bad_input("--sensors: '" + s + "' is not a sensor (gyro, accel, mag)");
  if (!sensors.empty() && !wanted(sensors, "gyro"))
    return bad_input("--sensors: every target's file carries the gyro; name it too");
  const SessionData& d = session.data();
  TargetCalibration c;
  c.generated_at = utc_now_iso8601();
  c.gyrocal_version = GYROCAL_VERSION;
  c.source = d.source_spec;
  c.session = session.dir();
  c.rate_hz = d.device.value("rate_hz", 0.0);
  c.gyro.sensitivity = fit.sensitivity;
  c.gyro.bias_dps = fit.params.bias_dps;
  c.gyro.rate_dps = d.plan.turntable.rpm * kDpsPerRpm;
  c.gyro.trust = {fit.verdict.accepted, fit.verdict.reasons};
  if (fit.temperature) {
    c.gyro.bias_slope_dps_per_c = fit.temperature->slope_dps_per_c;
    c.gyro.temp_span_c = gyro_temp_span_c(d);
  }

  const SensorInputs inputs = sensor_inputs(d);
  if (const GSensitivityResult g = estimate_g_sensitivity(inputs); g.fit && g.significant)
    c.gyro.g_sensitivity_dps_per_g = g.fit->g_dps_per_g;

  const AccelResult accel = calibrate_accelerometer(inputs, d.plan);
  if (!wanted(sensors, "accel")) {
    c.accel_absent = "left out (--sensors)";
  } else if (!accel.fit) {
    if (!sensors.empty())
      return bad_input("--sensors accel: the session has no accelerometer calibration: " +
                       accel.not_fitted);
    c.accel_absent = accel.not_fitted;
  } else {
    AccelForExport a;
    a.sensitivity = accel.fit->params.sensitivity();
    a.bias_g = accel.fit->params.bias_g;
    a.trust = trust_of(accel.verdict);
    if (accel.fit->temperature) {
      a.bias_slope_g_per_c = accel.fit->temperature->slope_g_per_c;
      if (const auto t = pose_temperatures(inputs.poses)) a.temp_span_c = t->span_c();
    }
    c.accel = a;
  }

  const MagResult mag = with_mag ? calibrate_magnetometer(inputs, d.plan) : MagResult{};
  if (!with_mag) {
    c.mag_absent = "this target holds no magnetometer";
  } else if (!wanted(sensors, "mag")) {
    c.mag_absent = "left out (--sensors)";
  } else if (!mag.fit) {
    if (!sensors.empty())
      return bad_input("--sensors mag: the session has no magnetometer calibration: " +
                       mag.not_fitted);
    c.mag_absent = mag.not_fitted;
  } else {
    MagForExport m;
    m.soft_iron = mag.fit->calibration.soft_iron;
    m.hard_iron_ut = mag.fit->calibration.hard_iron * *to_ut;
    m.field_ut = mag.fit->calibration.field_norm * *to_ut;
    m.trust = trust_of(mag.verdict);
    if (!(m.field_ut >= kEarthFieldMinUt && m.field_ut <= kEarthFieldMaxUt))
      return bad_input(fmt::format(
          "the magnetometer's fitted field is {:.4g} {}: as {} that is not the Earth's "
          "({}–{} µT), so its offsets would be wrong by a factor; give the readings' unit with "
          "--mag-unit (uT, nT, mG, gauss, T), or leave the magnetometer out (--sensors gyro,accel)",
          mag.fit->calibration.field_norm, mag_unit.empty() ? "uT" : mag_unit,
          mag_unit.empty() ? "µT" : mag_unit, kEarthFieldMinUt, kEarthFieldMaxUt));
    c.mag = m;
  }

  if (noise.empty()) {
    c.noise_absent = fmt::format(
        "the session has no still step of {:g} s or more to measure them on; give a still "
        "record with --noise-log FILE, or add such a step to the plan",
        kNoiseStepMinS);
  } else {
    const StaticStepNoise& still = noise.front();
    NoiseForExport n;
    const FilterNoise gyro = filter_noise(still.report);
    n.gyro_density_dps = gyro.density;
    n.gyro_walk_dps = gyro.walk;
    n.gyro_walk_is_limit = gyro.walk_is_limit;
    if (still.accel) {
      const FilterNoise a = filter_noise(*still.accel);
      n.accel_density_g = a.density;
      n.accel_walk_g = a.walk;
      n.accel_walk_is_limit = a.walk_is_limit;
    }
    n.measured_on = still.step_id == still.report.file ? still.step_id : "step " + still.step_id;
    c.noise = n;
  }
  return c;
}

Result<TargetFile> render_target(const TargetCalibration& c, const TargetExportOptions& options) {
  if (options.format == "px4") return px4_parameters(c, options.px4);
  if (options.format == "ardupilot") return ardupilot_parameters(c, options.instance);
  if (options.format == "openvins") return openvins_imu_chain(c);
  if (options.format == "imucal") return imucal_calibration(c);
  return bad_input("--format " + options.format +
                   ": not a target (px4, ardupilot, openvins, "
                   "imucal)");
}

}  // namespace gyrocal
