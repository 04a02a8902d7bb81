#include "core/model/geometry.hpp"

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

Eigen::Vector3d true_rate_dps(const Step& step, double rate_about_up_dps) {
  return rate_about_up_dps * up_axis(step);
}

}  // namespace gyrocal
