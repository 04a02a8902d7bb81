// The nonlinear path of fit_calibration: θ minimising Σ ρ(zᵢ) over the whitened residuals
// z = L⁻¹·(y − K·T⁻¹·w − b) with Σ = L·Lᵀ fixed, ρ = z² (χ²) or Huber. Internal to core.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "core/fit/fit.hpp"

namespace gyrocal::detail {

// The fitted steps stacked: their true rates, their readings (3n) and L⁻¹ for their 3n × 3n
// covariance (block-diagonal unless the bias's wander correlates the steps).
struct WhitenedSteps {
  std::vector<Eigen::Vector3d> true_rate_dps;
  Eigen::VectorXd mean_dps;
  Eigen::MatrixXd whitener;
};

struct NloptOutcome {
  ParamVector theta;
  FitTermination termination = FitTermination::kConverged;
  int evaluations = 0;
  std::string message;
};

// Objective (2·Σρ, equal to χ² for the L2 loss) and its gradient; exposed for tests.
double robust_objective(const WhitenedSteps& steps, const ParamVector& theta, FitLoss loss,
                        double huber_delta, ParamVector* gradient);

NloptOutcome refine_with_nlopt(const WhitenedSteps& steps, const ParamVector& start,
                               const FitOptions& options);

}  // namespace gyrocal::detail
