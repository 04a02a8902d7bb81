#include "core/fit/bias_drift.hpp"

#include <algorithm>

namespace gyrocal {

Eigen::MatrixXd bias_drift_shape(const std::vector<StepSpan>& spans, double t0) {
  const auto n = static_cast<Eigen::Index>(spans.size());
  Eigen::MatrixXd d = Eigen::MatrixXd::Zero(n, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const StepSpan& a = spans[static_cast<size_t>(i)];
    const double start_a = std::max(0.0, a.start_s - t0), length_a = std::max(0.0, a.duration_s);
    d(i, i) = start_a + length_a / 3;
    for (Eigen::Index j = 0; j < i; ++j) {
      const StepSpan& b = spans[static_cast<size_t>(j)];
      const double start_b = std::max(0.0, b.start_s - t0), length_b = std::max(0.0, b.duration_s);
      // Steps follow each other: the earlier one's midpoint. Were they to overlap (two steps
      // read from one recording), the smaller midpoint is the nearest covariance that stays
      // positive semi-definite.
      d(i, j) = d(j, i) = std::min(start_a + length_a / 2, start_b + length_b / 2);
    }
  }
  return d;
}

Eigen::MatrixXd per_axis(const Eigen::MatrixXd& d) {
  const Eigen::Index n = d.rows();
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(3 * n, 3 * n);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j)
      for (Eigen::Index r = 0; r < 3; ++r) out(3 * i + r, 3 * j + r) = d(i, j);
  return out;
}

}  // namespace gyrocal
