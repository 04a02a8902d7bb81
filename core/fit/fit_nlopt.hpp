// The nonlinear path of fit_calibration: θ minimising Σ ρ(zᵢ) over the whitened residuals
// z = L⁻¹·(y − K·T⁻¹·w − b) with Σ = L·Lᵀ fixed, ρ = z² (χ²) or Huber. Internal to core.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "core/fit/fit.hpp"

namespace gyrocal::detail {

struct WhitenedObservation {
  Eigen::Vector3d true_rate_dps;
  Eigen::Vector3d mean_dps;
  Eigen::Matrix3d whitener;  // L⁻¹
};

struct NloptOutcome {
  ParamVector theta;
  FitTermination termination = FitTermination::kConverged;
  int evaluations = 0;
  std::string message;
};

// Objective (2·Σρ, equal to χ² for the L2 loss) and its gradient; exposed for tests.
double robust_objective(const std::vector<WhitenedObservation>& obs, const ParamVector& theta,
                        FitLoss loss, double huber_delta, ParamVector* gradient);

NloptOutcome refine_with_nlopt(const std::vector<WhitenedObservation>& obs,
                               const ParamVector& start, const FitOptions& options);

}  // namespace gyrocal::detail
