#include "io/export/px4_params.hpp"

#include <fmt/format.h>

#include <Eigen/LU>

#include <cmath>

#include "core/base/units.hpp"
#include "io/export/dropped_terms.hpp"

namespace gyrocal {

namespace {

constexpr double kGaussPerMicrotesla = 0.01;
// MAV_PARAM_TYPE, as QGC writes the type column.
constexpr int kInt32 = 6, kReal32 = 9;
// PX4's documented range of the SCALE parameters (module.yaml: min 0.1, max 3.0).
constexpr double kScaleMin = 0.1, kScaleMax = 3.0;

class Rows {
 public:
  explicit Rows(const Px4Options& o) : options_(o) {}
  void real(const std::string& name, double value) {
    text += fmt::format("{}\t{}\t{}\t{}\t{}\n", options_.vehicle_id, options_.component_id, name,
                        qgc_real32(value), kReal32);
  }
  void integer(const std::string& name, int32_t value) {
    text += fmt::format("{}\t{}\t{}\t{}\t{}\n", options_.vehicle_id, options_.component_id, name,
                        value, kInt32);
  }
  std::string text;

 private:
  const Px4Options& options_;
};

void check_scale(const std::string& name, double value, std::vector<std::string>& notes) {
  if (value < kScaleMin || value > kScaleMax)
    notes.push_back(
        fmt::format("{} = {:.6g} is outside PX4's range [{}, {}]: PX4 will not "
                    "take it",
                    name, value, kScaleMin, kScaleMax));
}

}  // namespace

std::string qgc_real32(double value) {
  return fmt::format("{:.18f}", static_cast<double>(static_cast<float>(value)));
}

Result<TargetFile> px4_parameters(const TargetCalibration& c, const Px4Options& options) {
  if (options.instance < 0 || options.instance > 3)
    return bad_input(
        fmt::format("--instance {}: PX4 calibrates instances 0 to 3", options.instance));
  const auto missing = [](const char* sensor, const char* param) {
    return bad_input(
        fmt::format("px4: the {} has no device id: give --device-id (the {} PX4 reports: `listener "
                    "sensor_{}` on the vehicle, or the device_id field of a ULog's sensor topics)",
                    sensor, param, std::string(sensor) == "magnetometer" ? "mag" : sensor));
  };
  if (!options.gyro_id) return missing("gyro", "CAL_GYRO0_ID");
  if (c.accel && !options.accel_id) return missing("accel", "CAL_ACC0_ID");
  if (c.mag && !options.mag_id) return missing("magnetometer", "CAL_MAG0_ID");

  TargetFile out;
  Rows rows(options);
  const int n = options.instance;
  const char* axis = "XYZ";

  rows.integer(fmt::format("CAL_GYRO{}_ID", n), *options.gyro_id);
  for (int a = 0; a < 3; ++a)
    rows.real(fmt::format("CAL_GYRO{}_{}OFF", n, axis[a]), c.gyro.bias_dps[a] * kRadPerDeg);
  out.notes.push_back(gyro_gains_dropped(c.gyro, "PX4"));
  for (const std::string& s :
       {g_sensitivity_not_held(c.gyro, "PX4"), gyro_slope_not_held(c.gyro, "PX4")})
    if (!s.empty()) out.notes.push_back(s);

  if (c.accel) {
    rows.integer(fmt::format("CAL_ACC{}_ID", n), *options.accel_id);
    const Eigen::Vector3d scale = per_axis_scale(c.accel->sensitivity);
    for (int a = 0; a < 3; ++a)
      rows.real(fmt::format("CAL_ACC{}_{}OFF", n, axis[a]), c.accel->bias_g[a] * kMps2PerG);
    for (int a = 0; a < 3; ++a) {
      const std::string name = fmt::format("CAL_ACC{}_{}SCALE", n, axis[a]);
      rows.real(name, scale[a]);
      check_scale(name, scale[a], out.notes);
    }
    out.notes.push_back(accel_misalignment_dropped(*c.accel, "PX4"));
    if (auto s = accel_slope_not_held(*c.accel, "PX4"); !s.empty()) out.notes.push_back(s);
  }

  if (c.mag) {
    rows.integer(fmt::format("CAL_MAG{}_ID", n), *options.mag_id);
    const Eigen::Matrix3d s = c.mag->soft_iron.inverse();
    for (int a = 0; a < 3; ++a)
      rows.real(fmt::format("CAL_MAG{}_{}OFF", n, axis[a]),
                c.mag->hard_iron_ut[a] * kGaussPerMicrotesla);
    for (int a = 0; a < 3; ++a) {
      const std::string name = fmt::format("CAL_MAG{}_{}SCALE", n, axis[a]);
      rows.real(name, s(a, a));
      check_scale(name, s(a, a), out.notes);
    }
    rows.real(fmt::format("CAL_MAG{}_XODIAG", n), s(0, 1));
    rows.real(fmt::format("CAL_MAG{}_YODIAG", n), s(0, 2));
    rows.real(fmt::format("CAL_MAG{}_ZODIAG", n), s(1, 2));
  }

  // QGC's own header (ParameterManager::writeParametersToStream), then gyrocal's notes as
  // comments: QGC skips every line that starts with '#'.
  std::string& t = out.text;
  t += fmt::format("# Onboard parameters for Vehicle {}\n", options.vehicle_id);
  t += "#\n";
  t += "# Stack: PX4 Pro\n";
  t += fmt::format("# Calibration by gyrocal {} on {}\n", c.gyrocal_version, c.generated_at);
  std::vector<std::string> absent;
  if (!c.accel) absent.push_back("No accelerometer parameters: " + c.accel_absent);
  if (!c.mag) absent.push_back("No magnetometer parameters: " + c.mag_absent);
  t += provenance_comments(c, absent, out.notes);
  t += "#\n";
  t += "# Vehicle-Id Component-Id Name Value Type\n";
  t += rows.text;
  return out;
}

}  // namespace gyrocal
