// Generalised least squares with several variance components, estimated by REML, for a
// covariance that is not block-diagonal:
//
//   y = X·β + e,   cov(e) = V(θ) = A + Σ_k θ_k·S_k,   θ_k ≥ 0,
//
// with every matrix dense (3n × 3n for n steps). The calibration fit needs it when the gyro's
// bias wanders between steps: a random walk correlates every step with every other
// (core/fit/bias_drift.hpp), so the block-by-block algebra of core/fit/variance_component.hpp
// no longer applies. The likelihood is the same restricted one,
//
//   ℓ_R(θ) = −½ (log|V| + log|XᵀV⁻¹X| + yᵀPy),   P = V⁻¹ − V⁻¹X(XᵀV⁻¹X)⁻¹XᵀV⁻¹,
//
// with score ½(yᵀPS_kPy − tr PS_k), expected information ½ tr(PS_kPS_l) and observed information
// yᵀPS_kPS_lPy − ½ tr(PS_kPS_l), climbed as core/fit/reml_ascent.hpp does. At n ≤ 30 steps an
// evaluation is a few 90 × 90 products, cheap enough for the p-value's bootstrap
// (core/fit/gyro_p_value.cpp).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "core/fit/reml_ascent.hpp"

namespace gyrocal {

struct DenseModel {
  Eigen::MatrixXd x;                    // 3n × p regressors
  Eigen::VectorXd y;                    // 3n observations
  Eigen::MatrixXd a;                    // the known part of V
  std::vector<Eigen::MatrixXd> shapes;  // S_k, one per component
};

struct DenseFit {
  bool ok = false;            // false: V or XᵀV⁻¹X singular
  Eigen::VectorXd theta;      // the components used
  Eigen::MatrixXd theta_cov;  // their inverse information (the estimated ones; 0 elsewhere)
  Eigen::VectorXd beta;       // GLS at θ
  Eigen::MatrixXd beta_cov;   // (XᵀV⁻¹X)⁻¹
  double chi2 = 0;            // yᵀPy
  int iterations = 0;
};

Eigen::MatrixXd covariance_at(const DenseModel& model, const Eigen::VectorXd& theta);

// ℓ_R at θ with its score and information, as the climb reads them.
RemlPoint dense_reml_point(const DenseModel& model, const Eigen::VectorXd& theta);

// β at θ given.
DenseFit solve_dense_at(const DenseModel& model, const Eigen::VectorXd& theta);

// θ by REML from `start`, moving only the components with `estimate[k]`, within `bound`
// (core/fit/reml_ascent.hpp).
DenseFit fit_dense_reml(const DenseModel& model, const Eigen::VectorXd& start,
                        const std::vector<bool>& estimate, Bound bound = Bound::kZero);

}  // namespace gyrocal
