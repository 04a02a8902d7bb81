// The calibration fit: the 12 parameters from the steps' averaged captures.
//
// Each step i gives a mean reading y_i (3 axes) with standard errors s_i, and a true rate
// w_i = r_i·u_i from its reference rate r_i (σ_r,i) and its up axis u_i. Its covariance is
//
//   Σ_i = diag(s_i²) + M·(σ_r,i²·u_iu_iᵀ + r_i²·σ_p²·(I − u_iu_iᵀ))·Mᵀ
//
// (capture noise, the reference rate's own error along u, the placement error σ_p across u).
// The linear path solves the generalised least-squares problem y_i = M·w_i + b exactly (QR on
// the whitened system, Σ_i evaluated at the previous solution, two passes) and decomposes M
// into (K, α). The NLopt path minimises the same χ² — or a Huber loss on the whitened
// residuals — over the seed's nonlinear parameters θ, with analytic gradients.
//
// With a temperature reference T0, the bias is b0 + b1·(T_i − T0) for each step's mean
// temperature T_i: three more linear parameters.
//
// Uncertainty: cov(θ) = (Jᵀ Σ⁻¹ J)⁻¹, multiplied by χ²/dof when the fit is worse than its
// noise explains (never made smaller); a shared relative rpm uncertainty σ_s (one turntable
// for all steps, known only nominally) adds k_i·k_j·σ_s² to the gains' block. Steps with role
// `validate` are predicted, not fitted: their RMS error is the honest σ. Leave-one-out
// prediction residuals flag `suspect_steps`, removed one at a time, worst first, so that one
// bad step cannot make good ones look bad.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "core/model.hpp"
#include "core/plan.hpp"
#include "core/result.hpp"

namespace gyrocal {

struct FitObservation {
  std::string step_id;
  StepRole role = StepRole::kCalibrate;
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();  // u, unit vector in the sensor frame
  double rate_about_up_dps = 0;                   // r: signed reference rate (0 for static)
  double rate_std_dps = 0;                        // σ_r: this step's own reference error
  Eigen::Vector3d mean_dps = Eigen::Vector3d::Zero();
  Eigen::Vector3d sem_dps = Eigen::Vector3d::Zero();
  std::optional<double> temp_c;  // the capture's mean temperature, when measured

  Eigen::Vector3d true_rate_dps() const { return rate_about_up_dps * up; }
};

enum class FitMethod { kLinear, kNlopt };
enum class FitLoss { kL2, kHuber };
const char* to_string(FitMethod method);
const char* to_string(FitLoss loss);

struct FitOptions {
  FitMethod method = FitMethod::kLinear;
  FitLoss loss = FitLoss::kL2;       // kHuber needs kNlopt
  double huber_delta = 1.345;        // in standard errors of the whitened residual
  bool nlopt_seed_identity = false;  // start NLopt at the seed's θ0 instead of the closed form
  double placement_std_deg = 0.1;    // σ_p
  double shared_rate_rel_std = 0;    // σ_s
  double sem_floor_dps = 1e-6;       // keeps Σ invertible for perfectly quiet (simulated) data
  double p_value_min = 0.001;
  double suspect_sigma = 4.0;
  // When set, the bias follows the temperature, b(T) = b0 + b1·(T − T0), T0 this value (°C):
  // three more parameters, fitted in closed form (the NLopt path holds b1 at that solution).
  std::optional<double> temperature_reference_c;
  int max_evaluations = 20000;
  double xtol_abs = 1e-10;  // NLopt's step tolerance, in standard errors of θ

  bool is_valid(std::string* error) const;
};

struct StepResidual {
  std::string step_id;
  StepRole role = StepRole::kCalibrate;
  Eigen::Vector3d residual_dps = Eigen::Vector3d::Zero();  // y − prediction (fit or validation)
  Eigen::Vector3d sigma_dps = Eigen::Vector3d::Zero();     // sqrt(diag Σ_i)
  double chi2 = 0;                                         // rᵀ Σ⁻¹ r
  std::optional<Eigen::Vector3d> loo_residual_dps;         // prediction when left out
  std::optional<Eigen::Vector3d> loo_z;                    // ... in its standard errors
};

enum class FitTermination { kConverged, kMaxEvaluations, kFailure };

struct TemperatureBias {
  double reference_c = 0;                                     // T0
  Eigen::Vector3d slope_dps_per_c = Eigen::Vector3d::Zero();  // b1
  Eigen::Vector3d slope_std_dps_per_c = Eigen::Vector3d::Zero();
};

struct FitReport {
  CalibrationParams params;
  Eigen::Matrix3d sensitivity = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d correction = Eigen::Matrix3d::Identity();
  ParamCovariance covariance = ParamCovariance::Zero();
  ParamVector std = ParamVector::Zero();
  std::vector<StepResidual> steps;
  double rms_dps = 0;    // RMS of the fitted steps' residuals, all axes
  double sigma_dps = 0;  // sqrt(Σ r² / dof)
  double chi2 = 0;
  int dof = 0;
  std::optional<double> p_value;
  double covariance_scale = 1;  // the χ²/dof inflation applied (≥ 1)
  std::optional<double> loo_rms_dps;
  std::optional<double> validation_rms_dps;
  std::vector<std::string> suspect_steps;
  std::optional<TemperatureBias> temperature;  // when the fit modelled b(T)
  FitMethod method = FitMethod::kLinear;
  FitLoss loss = FitLoss::kL2;
  FitTermination termination = FitTermination::kConverged;
  int evaluations = 0;
  std::string message;

  // p-value at or above the threshold and no suspect steps.
  bool trustworthy(double p_value_min) const;
  std::string brief_report() const;
};

Result<FitReport> fit_calibration(const std::vector<FitObservation>& observations,
                                  const FitOptions& options = {});

// ∂(K·T⁻¹·w + b)/∂θ, 3×12, at θ for a true rate w.
Eigen::Matrix<double, 3, kParamCount> prediction_jacobian(const CalibrationParams& p,
                                                          const Eigen::Vector3d& w);

}  // namespace gyrocal
