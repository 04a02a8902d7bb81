#include "io/export/dropped_terms.hpp"

#include <fmt/format.h>

#include <cmath>

#include <Eigen/SVD>

#include "core/conventions/partial_correction.hpp"

namespace gyrocal {

namespace {
// A bound as the files state it: two significant digits, rounded up (a bound rounded down would
// no longer be one).
std::string up(double x) {
  if (!(x > 0) || !std::isfinite(x)) return fmt::format("{:g}", x);
  const double unit = std::pow(10.0, std::floor(std::log10(x)) - 1);
  return fmt::format("{:g}", std::ceil(x / unit * (1 - 1e-12)) * unit);
}
}  // namespace

std::string bound_text(double x) {
  return up(x);
}

std::string gyro_gains_dropped(const GyroForExport& gyro, const std::string& target) {
  const double e = worst_relative_error(Eigen::Matrix3d::Identity(), gyro.sensitivity);
  return fmt::format(
      "{} has no gyro scale nor misalignment: dropping the gyro's gains and angles leaves up "
      "to {} %: {} °/s at {:.4g} °/s",
      target, up(100 * e), up(e * gyro.rate_dps), gyro.rate_dps);
}

Eigen::Vector3d per_axis_scale(const Eigen::Matrix3d& sensitivity) {
  return sensitivity.diagonal().cwiseInverse();
}

std::string accel_misalignment_dropped(const AccelForExport& accel, const std::string& target) {
  const Eigen::Matrix3d applied = per_axis_scale(accel.sensitivity).asDiagonal();
  const double e = worst_relative_error(applied, accel.sensitivity);
  return fmt::format(
      "{}'s accelerometer has a scale per axis and no misalignment: dropping its angles "
      "leaves up to {} mg at 1 g",
      target, up(1000 * e));
}

double worst_gain(const Eigen::Matrix3d& m) {
  return Eigen::JacobiSVD<Eigen::Matrix3d>(m).singularValues()[0];
}

std::string g_sensitivity_not_held(const GyroForExport& gyro, const std::string& target) {
  if (!gyro.g_sensitivity_dps_per_g) return {};
  return fmt::format(
      "{} does not hold the gyro's g-sensitivity (measured beyond the 1 % level; gyrocal's "
      "own correction does not apply it either): up to {} °/s at 1 g",
      target, up(worst_gain(*gyro.g_sensitivity_dps_per_g)));
}

std::string gyro_slope_not_held(const GyroForExport& gyro, const std::string& target) {
  if (!gyro.bias_slope_dps_per_c) return {};
  return fmt::format(
      "{} does not hold the gyro bias's temperature slope (its thermal calibration is a "
      "procedure of its own): up to {} °/s across the session's {:.2g} °C, the bias "
      "taken at their middle",
      target, up(gyro.bias_slope_dps_per_c->cwiseAbs().maxCoeff() * gyro.temp_span_c / 2),
      gyro.temp_span_c);
}

std::string accel_slope_not_held(const AccelForExport& accel, const std::string& target) {
  if (!accel.bias_slope_g_per_c) return {};
  return fmt::format(
      "{} does not hold the accelerometer bias's temperature slope: up to {} mg across the "
      "session's {:.2g} °C, the bias taken at their middle",
      target, up(1000 * accel.bias_slope_g_per_c->cwiseAbs().maxCoeff() * accel.temp_span_c / 2),
      accel.temp_span_c);
}

}  // namespace gyrocal
