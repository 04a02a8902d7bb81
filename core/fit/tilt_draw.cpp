#include "core/fit/tilt_draw.hpp"

#include <cmath>

#include "core/model/geometry.hpp"

namespace gyrocal {

TiltShape tilt_shape(const Eigen::Vector3d& up, double rate_dps, const Eigen::Matrix3d& m) {
  const auto [e1, e2] = across_axes(up);
  TiltShape t;
  t.across.col(0) = rate_dps * m * e1;
  t.across.col(1) = rate_dps * m * e2;
  t.along = rate_dps * m * up;
  return t;
}

Eigen::Matrix3d tilt_shortening_covariance(const TiltShape& tilt, double lambda) {
  return lambda * lambda * tilt.along * tilt.along.transpose();
}

Eigen::Vector3d tilt_error(const TiltShape& tilt, double lambda, const Eigen::Vector2d& n) {
  const Eigen::Vector2d delta = std::sqrt(std::max(0.0, lambda)) * n;
  const double theta = delta.norm();
  // u turned by θ about an axis across it: sin θ across, cos θ along.
  const double across_scale = theta > 1e-8 ? std::sin(theta) / theta : 1.0;
  return across_scale * (tilt.across * delta) + (std::cos(theta) - (1 - lambda)) * tilt.along;
}

}  // namespace gyrocal
