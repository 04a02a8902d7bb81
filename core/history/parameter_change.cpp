#include "core/history/parameter_change.hpp"

#include <cmath>
#include <limits>

#include "core/base/distributions.hpp"

namespace gyrocal {

double moved_threshold_z(int parameters, double family_alpha) {
  const int m = parameters < 1 ? 1 : parameters;
  // z² is χ² with one degree of freedom: P(|z| > t) = α/m at t² = χ²₁'s (1 − α/m) point.
  return std::sqrt(chi_square_quantile(1 - family_alpha / m, 1));
}

ParameterChange parameter_change(double before, double before_std, double now, double now_std,
                                 double threshold_z) {
  ParameterChange c;
  c.delta = now - before;
  c.std = std::hypot(before_std, now_std);
  if (c.std > 0) {
    c.z = c.delta / c.std;
  } else if (c.delta != 0) {
    c.z = std::copysign(std::numeric_limits<double>::infinity(), c.delta);
  }
  c.moved = std::abs(c.z) > threshold_z;
  return c;
}

}  // namespace gyrocal
