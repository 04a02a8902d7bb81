// The information a plan's steps give the fit, Jᵀ (Σ + μ·D⊗I₃)⁻¹ J, built one step at a time in
// the order the steps are taken. With the gyro's bias walk (core/fit/bias_drift.hpp) the steps'
// errors are correlated, so a step's information is not its own Jᵀ Σ⁻¹ J: it is its
// innovation, the part of its reading that the steps before it do not already predict. Keeping
// the stacked covariance's Cholesky factor L and the whitened Jacobian L⁻¹J, a step appended at
// the end costs one triangular solve, and a candidate step can be judged without appending it —
// what the greedy plan design does for every candidate at every turn.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "core/fit/bias_drift.hpp"
#include "core/model/model.hpp"

namespace gyrocal {

// One step's part of the fit at the nominal sensor: its Jacobian J and its mean's covariance
// Σ without the walk.
struct StepTerms {
  Eigen::Matrix<double, 3, kParamCount> jacobian;
  Eigen::Matrix3d cov;
};

class SequentialInformation {
 public:
  // `bias_rw_dps_per_sqrt_s`: the walk's K (0: the steps' errors are independent); the walk
  // starts at the first step's start.
  explicit SequentialInformation(double bias_rw_dps_per_sqrt_s);

  // The information of the steps appended so far.
  const ParamCovariance& information() const { return information_; }

  // The information were `step`, spanning `span`, appended after the others (its span starts
  // at or after theirs); unchanged when its covariance is not positive definite.
  ParamCovariance with(const StepTerms& step, const StepSpan& span) const;

  void append(const StepTerms& step, const StepSpan& span);

 private:
  // The step's innovation: its Jacobian less what the steps before predict of it, whitened.
  struct Innovation {
    Eigen::Matrix<double, 3, kParamCount> whitened;  // its rows of L⁻¹J
    Eigen::MatrixXd left;                            // its rows of L left of the diagonal (3 × 3n)
    Eigen::Matrix3d diagonal;                        // its diagonal block of L
    bool ok = false;
  };
  Innovation innovation(const StepTerms& step, const StepSpan& span) const;

  double mu_ = 0;                // K²
  std::vector<StepSpan> spans_;  // the steps appended, in order
  Eigen::MatrixXd l_;            // the stacked covariance's Cholesky factor, 3n × 3n
  Eigen::MatrixXd whitened_;     // L⁻¹ J, 3n × 12
  ParamCovariance information_ = ParamCovariance::Zero();
};

}  // namespace gyrocal
