#include "io/export/openvins_yaml.hpp"

#include <fmt/format.h>

#include <Eigen/LU>

#include "core/base/units.hpp"
#include "core/conventions/matrix_factors.hpp"
#include "io/export/dropped_terms.hpp"

namespace gyrocal {

namespace {

std::string matrix_rows(const Eigen::Matrix3d& m) {
  const auto v = [&](int r, int c) { return m(r, c) + 0.0; };  // no "-0"
  std::string s;
  for (int r = 0; r < 3; ++r)
    s += fmt::format("    - [{:.12g}, {:.12g}, {:.12g}]\n", v(r, 0), v(r, 1), v(r, 2));
  return s;
}

}  // namespace

Result<TargetFile> openvins_imu_chain(const TargetCalibration& c) {
  if (!c.noise || !c.noise->accel_density_g)
    return bad_input(
        "openvins: OpenVINS's filter needs both sensors' noise figures: " +
        (c.noise ? c.noise->measured_on + " has no accelerometer readings" : c.noise_absent));
  if (!(c.noise->gyro_density_dps > 0) || !(*c.noise->accel_density_g > 0))
    return bad_input("openvins: " + c.noise->measured_on +
                     " shows no white noise on a sensor (its readings do not change): not a "
                     "noise measurement OpenVINS's filter can use");
  if (c.gyro.sensitivity.determinant() <= 0 || (c.accel && c.accel->sensitivity.determinant() <= 0))
    return bad_input(
        "openvins: a sensitivity matrix with a mirrored axis (determinant ≤ 0) has no "
        "triangular-times-rotation form; check the source's axes");
  TargetFile out;
  const LowerTimesRotation gyro = lower_times_rotation(c.gyro.sensitivity);
  const LowerTimesRotation accel =
      c.accel ? lower_times_rotation(c.accel->sensitivity) : LowerTimesRotation{};
  // Tg multiplies the specific force in m/s² and gives rad/s.
  const Eigen::Matrix3d tg =
      c.gyro.g_sensitivity_dps_per_g
          ? Eigen::Matrix3d(*c.gyro.g_sensitivity_dps_per_g * (kRadPerDeg / kMps2PerG))
          : Eigen::Matrix3d::Zero();

  out.notes.push_back(fmt::format(
      "OpenVINS holds no biases: it estimates them itself from zero; gyrocal's are gyro ({:.6g}, "
      "{:.6g}, {:.6g}) °/s{}",
      c.gyro.bias_dps[0], c.gyro.bias_dps[1], c.gyro.bias_dps[2],
      c.accel ? fmt::format(", accelerometer ({:.6g}, {:.6g}, {:.6g}) g", c.accel->bias_g[0],
                            c.accel->bias_g[1], c.accel->bias_g[2])
              : std::string()));
  if (c.accel)
    out.notes.push_back(
        "R_IMUtoACC: the accelerometer's frame taken as the gyro's; gyrocal's accelerometer fit "
        "sees gravity's magnitude, not the accelerometer's rotation against the gyro, so the "
        "rotation here is the one inside its own sensitivity (its axes' misalignment), not the "
        "mounting between the two");
  else
    out.notes.push_back(
        "Ta and R_IMUtoACC: identity, the session has no accelerometer "
        "calibration (" +
        c.accel_absent + ")");
  if (c.gyro.g_sensitivity_dps_per_g)
    out.notes.push_back(
        "Tg: the gyro's g-sensitivity as measured at rest, which gyrocal's own correction does "
        "not apply: OpenVINS's rates differ from gyrocal's by Tg·a, up to " +
        bound_text(worst_gain(*c.gyro.g_sensitivity_dps_per_g)) + " °/s at 1 g");
  else
    out.notes.push_back("Tg: zero, the gyro's g-sensitivity not shown beyond the 1 % level");
  for (const std::string& s : {gyro_slope_not_held(c.gyro, "OpenVINS"),
                               c.accel ? accel_slope_not_held(*c.accel, "OpenVINS") : ""})
    if (!s.empty()) out.notes.push_back(s);

  const NoiseForExport& n = *c.noise;
  std::string& t = out.text;
  t += "%YAML:1.0\n";
  t += "\n";
  t += fmt::format("# IMU intrinsics and noise for OpenVINS: calibration by gyrocal {} on {}\n",
                   c.gyrocal_version, c.generated_at);
  t += provenance_comments(c, {"Noise: the worst axis of the Allan analysis of " + n.measured_on},
                           out.notes);
  t += "\n";
  t += "imu0:\n";
  t += "  T_i_b:\n";
  t += "    - [1.0, 0.0, 0.0, 0.0]\n    - [0.0, 1.0, 0.0, 0.0]\n"
       "    - [0.0, 0.0, 1.0, 0.0]\n    - [0.0, 0.0, 0.0, 1.0]\n";
  t += fmt::format("  accelerometer_noise_density: {:.6e}  # m/s^2/sqrt(Hz)\n",
                   *n.accel_density_g * kMps2PerG);
  t += fmt::format("  accelerometer_random_walk: {:.6e}  # m/s^3/sqrt(Hz){}\n",
                   n.accel_walk_g.value_or(0) * kMps2PerG,
                   n.accel_walk_is_limit ? ", an upper limit: the record does not show it" : "");
  t += fmt::format("  gyroscope_noise_density: {:.6e}  # rad/s/sqrt(Hz)\n",
                   n.gyro_density_dps * kRadPerDeg);
  t += fmt::format("  gyroscope_random_walk: {:.6e}  # rad/s^2/sqrt(Hz){}\n",
                   n.gyro_walk_dps * kRadPerDeg,
                   n.gyro_walk_is_limit ? ", an upper limit: the record does not show it" : "");
  t += "  model: \"kalibr\"\n";
  t += "  rostopic: /imu0\n";
  t += "  time_offset: 0.0\n";
  t += fmt::format("  update_rate: {:.6g}\n", c.rate_hz);
  t += "  # w_m = Tw * R_IMUtoGYRO * w + Tg * a + b_g (Tw lower triangular)\n";
  t += "  Tw:\n" + matrix_rows(gyro.lower);
  t += "  R_IMUtoGYRO:\n" + matrix_rows(gyro.rotation);
  t += "  # a_m = Ta * R_IMUtoACC * a + b_a (Ta lower triangular)\n";
  t += "  Ta:\n" + matrix_rows(accel.lower);
  t += "  R_IMUtoACC:\n" + matrix_rows(accel.rotation);
  t += "  # rad/s per m/s^2\n";
  t += "  Tg:\n" + matrix_rows(tg);
  return out;
}

}  // namespace gyrocal
