#include "io/export/ardupilot_params.hpp"

#include <fmt/format.h>

#include <Eigen/LU>

#include <cmath>

#include "core/base/units.hpp"
#include "io/export/dropped_terms.hpp"

namespace gyrocal {

namespace {

constexpr double kMilligaussPerMicrotesla = 10;
// The parameters' documented ranges (AP_InertialSensor.cpp and AP_Compass.cpp var_info).
constexpr double kAccScaleMin = 0.8, kAccScaleMax = 1.2;
constexpr double kAccOffsetMax = 3.5;   // m/s²
constexpr double kCompassOfsMax = 400;  // milligauss

// The parameter's name for the instance: INS_GYROFFS_X, INS_GYR2OFFS_X, INS_ACC3SCAL_X;
// COMPASS_OFS_X, COMPASS_OFS2_X.
std::string ins_name(const char* sensor, const char* what, int instance, char axis) {
  return fmt::format("INS_{}{}{}_{}", sensor, instance == 0 ? "" : std::to_string(instance + 1),
                     what, axis);
}

std::string compass_name(const char* what, int instance, char axis) {
  return instance == 0 ? fmt::format("COMPASS_{}_{}", what, axis)
                       : fmt::format("COMPASS_{}{}_{}", what, instance + 1, axis);
}

void range_note(const std::string& name, double value, double lo, double hi, const char* unit,
                std::vector<std::string>& notes) {
  if (value < lo || value > hi)
    notes.push_back(fmt::format("{} = {:.6g}{} is outside ArduPilot's documented range [{}, {}]",
                                name, value, unit, lo, hi));
}

}  // namespace

Result<TargetFile> ardupilot_parameters(const TargetCalibration& c, int instance) {
  if (instance < 0 || instance > 2)
    return bad_input(fmt::format("--instance {}: ArduPilot calibrates instances 0 to 2", instance));
  TargetFile out;
  std::string rows;
  const auto row = [&](const std::string& name, double value) {
    rows += fmt::format("{:<16} {:.9g}\n", name, value);
  };
  const char* axis = "XYZ";

  for (int a = 0; a < 3; ++a)
    row(ins_name("GYR", "OFFS", instance, axis[a]), c.gyro.bias_dps[a] * kRadPerDeg);
  out.notes.push_back(gyro_gains_dropped(c.gyro, "ArduPilot"));
  for (const std::string& s :
       {g_sensitivity_not_held(c.gyro, "ArduPilot"), gyro_slope_not_held(c.gyro, "ArduPilot")})
    if (!s.empty()) out.notes.push_back(s);

  if (c.accel) {
    const Eigen::Vector3d scale = per_axis_scale(c.accel->sensitivity);
    for (int a = 0; a < 3; ++a) {
      const std::string name = ins_name("ACC", "OFFS", instance, axis[a]);
      row(name, c.accel->bias_g[a] * kMps2PerG);
      range_note(name, c.accel->bias_g[a] * kMps2PerG, -kAccOffsetMax, kAccOffsetMax, " m/s²",
                 out.notes);
    }
    for (int a = 0; a < 3; ++a) {
      const std::string name = ins_name("ACC", "SCAL", instance, axis[a]);
      row(name, scale[a]);
      range_note(name, scale[a], kAccScaleMin, kAccScaleMax, "", out.notes);
    }
    out.notes.push_back(accel_misalignment_dropped(*c.accel, "ArduPilot"));
    if (auto s = accel_slope_not_held(*c.accel, "ArduPilot"); !s.empty()) out.notes.push_back(s);
  }

  if (c.mag) {
    const Eigen::Matrix3d m = c.mag->soft_iron.inverse();
    for (int a = 0; a < 3; ++a) {
      const std::string name = compass_name("OFS", instance, axis[a]);
      const double ofs = -c.mag->hard_iron_ut[a] * kMilligaussPerMicrotesla;  // added, not taken
      row(name, ofs);
      range_note(name, ofs, -kCompassOfsMax, kCompassOfsMax, " mG", out.notes);
    }
    for (int a = 0; a < 3; ++a) row(compass_name("DIA", instance, axis[a]), m(a, a));
    row(compass_name("ODI", instance, 'X'), m(0, 1));
    row(compass_name("ODI", instance, 'Y'), m(0, 2));
    row(compass_name("ODI", instance, 'Z'), m(1, 2));
  }

  std::string& t = out.text;
  t += fmt::format("# ArduPilot parameters: calibration by gyrocal {} on {}\n", c.gyrocal_version,
                   c.generated_at);
  std::vector<std::string> extra = {
      "Load with MAVProxy's `param load FILE`, Mission Planner's Config > Full Parameter List > "
      "Load from file, or --defaults FILE."};
  if (!c.accel) extra.push_back("No accelerometer parameters: " + c.accel_absent);
  if (!c.mag) extra.push_back("No compass parameters: " + c.mag_absent);
  t += provenance_comments(c, extra, out.notes);
  t += rows;
  return out;
}

}  // namespace gyrocal
