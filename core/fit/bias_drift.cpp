#include "core/fit/bias_drift.hpp"

#include <algorithm>

namespace gyrocal {

namespace {

// A span's start and length from t₀, neither negative.
StepSpan from_t0(const StepSpan& s, double t0) {
  return {std::max(0.0, s.start_s - t0), std::max(0.0, s.duration_s)};
}

double own_shape(const StepSpan& a) {
  return a.start_s + a.duration_s / 3;
}

// Steps follow each other: the earlier one's midpoint. Were they to overlap (two steps read
// from one recording), the smaller midpoint is the nearest covariance that stays positive
// semi-definite.
double shared_shape(const StepSpan& a, const StepSpan& b) {
  return std::min(a.start_s + a.duration_s / 2, b.start_s + b.duration_s / 2);
}

}  // namespace

Eigen::MatrixXd bias_drift_shape(const std::vector<StepSpan>& spans, double t0) {
  const auto n = static_cast<Eigen::Index>(spans.size());
  Eigen::MatrixXd d = Eigen::MatrixXd::Zero(n, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const StepSpan a = from_t0(spans[static_cast<size_t>(i)], t0);
    d(i, i) = own_shape(a);
    for (Eigen::Index j = 0; j < i; ++j)
      d(i, j) = d(j, i) = shared_shape(a, from_t0(spans[static_cast<size_t>(j)], t0));
  }
  return d;
}

Eigen::VectorXd bias_drift_row(const std::vector<StepSpan>& before, const StepSpan& next,
                               double t0) {
  const auto n = static_cast<Eigen::Index>(before.size());
  const StepSpan a = from_t0(next, t0);
  Eigen::VectorXd row(n + 1);
  for (Eigen::Index j = 0; j < n; ++j)
    row[j] = shared_shape(a, from_t0(before[static_cast<size_t>(j)], t0));
  row[n] = own_shape(a);
  return row;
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
