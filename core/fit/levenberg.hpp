// Levenberg's damped Gauss–Newton for the small weighted least-squares fits (the
// accelerometer's, the magnetometer's): minimises |r(θ)|² over θ for whitened residuals r.
// `residuals(θ)` gives r, or nothing where θ is not allowed (a gain ≤ 0, a quadric that is no
// ellipsoid); `jacobian(θ)` gives ∂r/∂θ. Each step solves (JᵀJ + λ·diag JᵀJ)·δ = −Jᵀr, λ shrinking
// tenfold after a step that lowers |r|² and growing tenfold after one that does not; the fit
// stops when a step lowers |r|² by less than a relative 1e-12, when none does, or after
// `max_iterations`.
#pragma once

#include <Eigen/Core>
#include <functional>
#include <optional>

namespace gyrocal {

struct LevenbergFit {
  Eigen::VectorXd theta;
  int iterations = 0;
};

using Residuals = std::function<std::optional<Eigen::VectorXd>(const Eigen::VectorXd&)>;
using ResidualJacobian = std::function<Eigen::MatrixXd(const Eigen::VectorXd&)>;

// `theta` must be allowed (residuals(theta) not empty).
LevenbergFit levenberg_marquardt(Eigen::VectorXd theta, const Residuals& residuals,
                                 const ResidualJacobian& jacobian, int max_iterations = 100);

// ∂f/∂θ at `theta` by central differences, θ_k moved by ±step[k]: the Jacobians of these fits,
// and of what they report as a function of θ.
Eigen::MatrixXd central_differences(const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& f,
                                    const Eigen::VectorXd& theta, const Eigen::VectorXd& step);

}  // namespace gyrocal
