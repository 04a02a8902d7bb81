// Generalised least squares with one variance component, estimated from the data by REML.
//
//   y_i = X_i·β + e_i,   cov(e_i) = V_i(λ) = A_i + λ·B_i,   λ ≥ 0,   blocks i = 1..n of 3 rows
//
// where every axis sees the same regressors z_i (q of them): X_i = I₃ ⊗ z_iᵀ, so that axis r
// reads z_iᵀ·β_r and β = (β_x, β_y, β_z). The normal matrices are then Kronecker products,
// XᵢᵀWXᵢ = W ⊗ z_iz_iᵀ, which keeps an evaluation cheap enough for a bootstrap.
//
// In the calibration fit A_i is what a step knows of itself (its capture noise, its reference
// rate's own error) and B_i = r_i²·M·(I − u_iu_iᵀ)·Mᵀ the shape of a placement error, so that
// λ = σ_p², the fixture's tilt variance in rad² per direction across u.
//
// λ maximises the restricted (residual) likelihood of Patterson and Thompson,
//
//   ℓ_R(λ) = −½ (log|V| + log|XᵀV⁻¹X| + yᵀPy),   P = V⁻¹ − V⁻¹X(XᵀV⁻¹X)⁻¹XᵀV⁻¹,
//
// climbed as core/fit/reml_ascent.hpp does: score ½(yᵀPBPy − tr PB), expected information
// ½ tr(PBPB), observed yᵀPBPBPy − ½ tr(PBPB), all accumulated block by block. REML, not maximum
// likelihood: ML ignores the degrees of freedom that β takes and puts λ low by about p/n. The
// information gives λ's standard error.
//
// yᵀPy is the fit's χ². With λ estimated it is no longer χ² on n−p degrees of freedom (REML
// adjusts λ to the scatter it sees), so the fit's p-value comes from a parametric bootstrap
// (core/fit/gyro_p_value.cpp): χ² recomputed at λ re-estimated without its bound (Bound,
// core/fit/reml_ascent.hpp), on the observed steps and on each draw from the fitted model.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "core/fit/reml_ascent.hpp"

namespace gyrocal {

// The regressor counts supported: 4 (w, 1) and 5 (w, 1, T − T0).
inline constexpr int kMinRegressors = 4, kMaxRegressors = 5;

struct VarianceBlock {
  Eigen::VectorXd z;  // the regressors every axis sees (kMinRegressors … kMaxRegressors)
  Eigen::Vector3d y = Eigen::Vector3d::Zero();
  Eigen::Matrix3d a = Eigen::Matrix3d::Identity();  // the known part of the covariance
  Eigen::Matrix3d b = Eigen::Matrix3d::Zero();      // the shape λ multiplies
};

struct VarianceFit {
  bool ok = false;           // false: V or XᵀV⁻¹X singular
  double lambda = 0;         // λ used
  double lambda_std = 0;     // sqrt of the inverse information; 0 when λ was given
  bool estimated = false;    // λ from the data (fit_variance_component), not given
  Eigen::VectorXd beta;      // the GLS solution at λ: (β_x, β_y, β_z)
  Eigen::MatrixXd beta_cov;  // (XᵀV⁻¹X)⁻¹, from the QR factor of the whitened rows
  double chi2 = 0;           // yᵀPy
  int iterations = 0;
};

// (AᵀA)⁻¹ from the column-pivoting QR factor of A (A = Q·R·Pᵀ: P·R⁻¹·R⁻ᵀ·Pᵀ), never from
// an explicit inverse of the normal matrix, whose condition number is A's squared.
Eigen::MatrixXd inverse_normal_matrix(const Eigen::MatrixXd& a);

// X_i = I₃ ⊗ z_iᵀ, the block's 3 × 3q regressor.
Eigen::MatrixXd block_regressor(const VarianceBlock& block);

// β by generalised least squares with λ given.
VarianceFit solve_gls_at(const std::vector<VarianceBlock>& blocks, double lambda);

// ℓ_R at λ with its score and information, as the climb reads them.
RemlPoint variance_component_point(const std::vector<VarianceBlock>& blocks, double lambda);

// λ and β by REML, starting from `lambda_start` (≥ 0 with Bound::kZero).
VarianceFit fit_variance_component(const std::vector<VarianceBlock>& blocks, double lambda_start,
                                   Bound bound = Bound::kZero);

}  // namespace gyrocal
