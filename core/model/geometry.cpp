#include "core/model/geometry.hpp"

#include <Eigen/Geometry>
#include <cmath>

#include "core/base/units.hpp"

namespace gyrocal {

Eigen::Vector3d up_axis(const Step& step) {
  const double theta = step.tilt_deg * kRadPerDeg;
  return std::cos(theta) * step.principal.unit() + std::sin(theta) * step.secondary.unit();
}

double direction_sign(Direction direction) {
  return direction == Direction::kCw ? -1.0 : 1.0;
}

double nominal_rate_about_up_dps(const Plan& plan, const Step& step) {
  if (step.role == StepRole::kStatic) return 0.0;
  const double rpm = step.rpm.value_or(plan.turntable.rpm);
  return direction_sign(plan.turntable.direction) * rpm * kDpsPerRpm;
}

std::pair<Eigen::Vector3d, Eigen::Vector3d> across_axes(const Eigen::Vector3d& u) {
  const Eigen::Vector3d any =
      std::abs(u.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d e1 = u.cross(any).normalized();
  return {e1, u.cross(e1)};
}

Eigen::Vector3d true_rate_dps(const Step& step, double rate_about_up_dps) {
  return rate_about_up_dps * up_axis(step);
}

}  // namespace gyrocal
