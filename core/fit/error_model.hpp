// The error model of one step: the covariance Σᵢ of its averaged reading, the one the fit
// weighs the step by and the plan advisor predicts with (docs/theory.md).
//
// A step reads y = M·(r·u') + e: M the sensitivity, r the reference rate about the platter's
// axis u, u' that axis as the cube really sits, e the capture's noise. Its covariance at M, in
// two parts:
//   known      M·(σ_r² + r²·λ²)·u·uᵀ·Mᵀ + diag(sem²): the reference's own error along u, the
//              capture noise, and the tilt's second-order shortening of the rate along u (to
//              r·cos θ, whose spread is r·σ_p² since θ² is σ_p² times a χ² with 2 dof);
//   placement  r²·M·(I − u·uᵀ)·Mᵀ: the shape that λ = σ_p² (rad², the placement error per
//              direction) multiplies, the rate tipped across u.
// The second-order term enters the known part at the current estimate of λ; its mean (−r·σ_p²,
// common to every rotating step) the fit takes out of the steps' true rates
// (FitObservation::tilt_scale), or it would go into the gains.
#pragma once

#include <Eigen/Core>

namespace gyrocal {

struct StepErrorInputs {
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();      // u, unit vector in the sensor frame
  double rate_about_up_dps = 0;                       // r (0 for a static step)
  double rate_std_dps = 0;                            // σ_r, the reference's own error
  Eigen::Vector3d sem_dps = Eigen::Vector3d::Zero();  // the capture mean's standard errors
};

struct StepErrorCovariance {
  Eigen::Matrix3d known = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d placement = Eigen::Matrix3d::Zero();  // multiplied by λ
  Eigen::Matrix3d at(double lambda) const { return known + lambda * placement; }
};

// Σᵢ at sensitivity `m`, with the second-order tilt term at `lambda_now`. Standard errors below
// `sem_floor_dps` count as it: no capture is known better than its data's resolution allows.
StepErrorCovariance step_error_covariance(const StepErrorInputs& step, const Eigen::Matrix3d& m,
                                          double sem_floor_dps, double lambda_now);

}  // namespace gyrocal
