// The gyro's bias wandering between steps, as a random walk: b(t) = b + W(t), W(t₀) = 0 at
// the first step's start, Var W(t) = μ·(t − t₀) per axis, μ = K² with K the rate random walk
// (°/s/√s, the Allan deviation's K). A step's mean reads the walk averaged over its span, so
// that two steps i and j share
//
//   Cov(W̄_i, W̄_j) = μ·D_ij,   D_ij = m_i (the earlier step's midpoint) for i ≠ j,
//                               D_ii = a_i + T_i/3 (its start plus a third of its length),
//
// times counted from t₀ (the average of min(s, t) over the two spans). The fit's bias is
// then b, the bias at the first step's start; every step after it is a little less
// comparable with it, and with the steps far from it in time.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace gyrocal {

// A step's span on the session's clock, in seconds.
struct StepSpan {
  double start_s = 0;
  double duration_s = 0;
};

// D, n × n, for the steps' spans, times counted from t₀ (`t0_s`, at or before every start).
Eigen::MatrixXd bias_drift_shape(const std::vector<StepSpan>& spans, double t0_s);

// The row of D for a step `next` taken after the steps `before`: D_{next,i} for each of them,
// then D_{next,next} last (n + 1 entries). bias_drift_shape's last row, without the rest.
Eigen::VectorXd bias_drift_row(const std::vector<StepSpan>& before, const StepSpan& next,
                               double t0_s);

// D ⊗ I₃: the shape μ multiplies in the steps' stacked 3n × 3n covariance.
Eigen::MatrixXd per_axis(const Eigen::MatrixXd& d);

}  // namespace gyrocal
