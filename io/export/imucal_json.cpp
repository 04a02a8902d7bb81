#include "io/export/imucal_json.hpp"

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "core/base/units.hpp"
#include "core/conventions/matrix_factors.hpp"
#include "io/export/dropped_terms.hpp"

namespace gyrocal {

namespace {

nlohmann::json rows_of(const Eigen::Matrix3d& m) {
  nlohmann::json out = nlohmann::json::array();
  for (int r = 0; r < 3; ++r)
    out.push_back({m(r, 0) + 0.0, m(r, 1) + 0.0, m(r, 2) + 0.0});  // no -0
  return out;
}

nlohmann::json vector_of(const Eigen::Vector3d& v) {
  return {v[0] + 0.0, v[1] + 0.0, v[2] + 0.0};
}

}  // namespace

Result<TargetFile> imucal_calibration(const TargetCalibration& c) {
  if (!c.accel)
    return bad_input("imucal: the session has no accelerometer calibration (" + c.accel_absent +
                     "); imucal's calibration holds both sensors");
  TargetFile out;
  // The accelerometer's sensitivity per m/s²: raw g per true m/s².
  const GainsTimesUnitRows acc = gains_times_unit_rows(c.accel->sensitivity / kMps2PerG);
  const GainsTimesUnitRows gyr = gains_times_unit_rows(c.gyro.sensitivity);
  const Eigen::Matrix3d k_ga = c.gyro.g_sensitivity_dps_per_g
                                   ? Eigen::Matrix3d(*c.gyro.g_sensitivity_dps_per_g / kMps2PerG)
                                   : Eigen::Matrix3d::Zero();
  if (c.gyro.g_sensitivity_dps_per_g)
    out.notes.push_back(fmt::format(
        "K_ga: the gyro's g-sensitivity as measured at rest, which gyrocal's own correction "
        "does not apply: imucal's rates differ from gyrocal's by K_ga·acc, up to {} °/s at 1 g",
        bound_text(worst_gain(*c.gyro.g_sensitivity_dps_per_g))));
  for (const std::string& s :
       {gyro_slope_not_held(c.gyro, "imucal"), accel_slope_not_held(*c.accel, "imucal")})
    if (!s.empty()) out.notes.push_back(s);
  if (!c.mag)
    out.notes.push_back("imucal holds no magnetometer");
  else
    out.notes.push_back(
        "imucal holds no magnetometer: its hard and soft iron are in gyrocal's "
        "own JSON (export --format json)");

  std::string comment = fmt::format(
      "Turntable calibration by gyrocal {} on {}; session {}; "
      "source {}.",
      c.gyrocal_version, c.generated_at, c.session, c.source);
  for (const std::string& mark : untrustworthy_marks(c)) comment += " " + mark + ".";
  for (const std::string& note : out.notes) comment += " " + note + ".";

  // The key order imucal's own to_json writes (its dataclass fields, then the type and version).
  nlohmann::ordered_json j;
  j["acc_unit"] = "m/s^2";
  j["gyr_unit"] = "deg/s";
  j["from_acc_unit"] = "g";
  j["from_gyr_unit"] = "deg/s";
  j["comment"] = comment;
  j["K_a"] = rows_of(acc.gains.asDiagonal());
  j["R_a"] = rows_of(acc.unit_rows);
  j["b_a"] = vector_of(c.accel->bias_g);
  j["K_g"] = rows_of(gyr.gains.asDiagonal());
  j["R_g"] = rows_of(gyr.unit_rows);
  j["K_ga"] = rows_of(k_ga);
  j["b_g"] = vector_of(c.gyro.bias_dps);
  j["cal_type"] = "Turntable";
  j["_format_version"] = "2.0.0";
  out.text = j.dump(4) + "\n";
  return out;
}

}  // namespace gyrocal
