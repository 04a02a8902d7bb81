// The gyro fit's inputs and what it reports (core/fit/fit.hpp fits them): each step's
// observation, the options, the report with its residuals, estimates and verdict. The fit's
// concerns (core/fit/gyro_*.hpp, core/fit/verdict.hpp) pass these between them.
#pragma once

#include <Eigen/Core>
#include <array>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/base/result.hpp"
#include "core/model/model.hpp"
#include "core/model/plan.hpp"

namespace gyrocal {

struct FitObservation {
  std::string step_id;
  StepRole role = StepRole::kCalibrate;
  // A rotating step's static window: its seconds with the platter stopped, before it turned,
  // where the gyro reads its bias at that placement (a zero-rate observation, as a static
  // step). With the bias's wander in the model, it ties the step's own bias.
  bool static_window = false;
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();  // u, unit vector in the sensor frame
  double rate_about_up_dps = 0;                   // r: signed reference rate (0 for static)
  double rate_std_dps = 0;                        // σ_r: this step's own reference error
  Eigen::Vector3d mean_dps = Eigen::Vector3d::Zero();
  Eigen::Vector3d sem_dps = Eigen::Vector3d::Zero();
  std::optional<double> temp_c;  // the capture's mean temperature, when measured
  // When the capture started on a clock the session's steps share (s), and how long its mean
  // spans: the bias's wander between steps is modelled when every step has one.
  std::optional<double> start_s;
  double duration_s = 0;

  // E[cos θ] of the cube's tilt θ off u: the rate the sensor sees along u is r·cos θ, on
  // average r·(1 − σ_p²). The fit sets it once it knows σ_p² (1 until then).
  double tilt_scale = 1;

  Eigen::Vector3d true_rate_dps() const { return rate_about_up_dps * tilt_scale * up; }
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
  // σ_p's prior, used when it cannot be estimated. This and the verdict's thresholds below
  // default to the plan's (core/model/plan.hpp), where an operator sets them.
  double placement_std_deg = Turntable{}.placement_std_deg;
  bool estimate_placement = true;  // estimate σ_p from the residuals (REML)
  int min_placement_dof = 3;       // degrees of freedom needed to estimate σ_p
  // The bias's wander between steps, a random walk of K °/s/√s (core/fit/bias_drift.hpp):
  // estimated with σ_p when the steps have start times and enough degrees of freedom,
  // otherwise `bias_rw_dps_per_sqrt_s` (0: the bias held constant).
  bool estimate_bias_rw = true;
  double bias_rw_dps_per_sqrt_s = 0;
  int p_value_draws = 400;         // bootstrap draws for the p-value when σ_p is estimated
  double shared_rate_rel_std = 0;  // σ_s
  double sem_floor_dps = 1e-6;     // keeps Σ invertible for perfectly quiet (simulated) data
  // The plan's verdict thresholds: the p-value's range, suspect_sigma, max_pose_error_deg,
  // accept_unchecked, and the standard errors every parameter must reach with the groups that
  // may stay beyond them (fit.max_gain_std, max_alpha_std_rad, max_bias_std_dps, accept_weak).
  VerdictThresholds verdict;
  // What would bring parameter k of the fit so far (its std, its placement error) within its
  // tolerance, in words ("add a static step (20 s, the platter stopped) (predicted ±0.0067 °/s)"):
  // the plan advisor's suggestion, which the caller supplies (core/design depends on the fit,
  // not the other way round). Empty: none known.
  std::function<std::string(int k, const struct FitReport& report)> precision_fix;
  // Steps left out of the fit because they failed their live checks: named in the verdict.
  std::vector<std::string> failed_steps;
  // When set, the bias follows the temperature, b(T) = b0 + b1·(T − T0), T0 this value (°C):
  // three more parameters, fitted in closed form (the NLopt path holds b1 at that solution).
  std::optional<double> temperature_reference_c;
  int max_evaluations = 20000;
  double xtol_abs = 1e-10;  // NLopt's step tolerance, in standard errors of θ
};

// Refused (bad_input, "fit options: …"): a figure out of its range, the Huber loss without
// the nlopt method.
Status validate_fit_options(const FitOptions& options);

struct StepResidual {
  std::string step_id;
  StepRole role = StepRole::kCalibrate;
  bool static_window = false;  // the step's static window (FitObservation::static_window)
  Eigen::Vector3d residual_dps = Eigen::Vector3d::Zero();  // y − prediction (fit or validation)
  Eigen::Vector3d sigma_dps = Eigen::Vector3d::Zero();     // sqrt(diag Σ_i)
  double chi2 = 0;                                         // rᵀ Σ⁻¹ r
  std::optional<Eigen::Vector3d> loo_residual_dps;         // prediction when left out
  std::optional<Eigen::Vector3d> loo_z;                    // ... in its standard errors
  // A validate step's residual in its standard errors, the parameters' uncertainty included.
  std::optional<Eigen::Vector3d> validation_z;
  // The fine pose check (a rotating step): how far the platter's axis sat from the step's up
  // axis, degrees, as the calibration fitted without the step sees it — its residual across u
  // over the rate — and that figure's standard error.
  std::optional<double> pose_error_deg, pose_error_std_deg;
};

enum class FitTermination { kConverged, kMaxEvaluations, kFailure };
const char* to_string(FitTermination termination);

struct TemperatureBias {
  double reference_c = 0;                                     // T0
  Eigen::Vector3d slope_dps_per_c = Eigen::Vector3d::Zero();  // b1
  Eigen::Vector3d slope_std_dps_per_c = Eigen::Vector3d::Zero();
};

// σ_p, the placement error the fit used: estimated, or the plan's prior and why.
struct PlacementEstimate {
  double std_deg = 0;
  std::optional<double> std_std_deg;  // its standard error, when estimated
  bool estimated = false;
  double prior_deg = 0;
  std::string note;  // why the prior was used, when it was
};

// K, the bias's random walk the fit used: estimated, given, or not modelled and why.
struct BiasDriftEstimate {
  bool modelled = false;  // the steps' times entered the covariance
  bool estimated = false;
  double rw_dps_per_sqrt_s = 0;
  std::optional<double> rw_std_dps_per_sqrt_s;  // its standard error, when estimated
  std::string note;                             // why it was not estimated, when it was not
};

enum class VerdictStatus { kTrustworthy, kNotTrustworthy, kNotChecked };
const char* to_string(VerdictStatus status);

// One parameter group's precision: its standard errors against the plan's tolerance.
struct GroupPrecision {
  ParamBlock group = ParamBlock::kGain;
  double worst_std = 0;  // the group's largest standard error
  int worst = 0;         // whose (index into θ)
  double tolerance = 0;
  bool ok = true;              // every std of the group within the tolerance
  bool accepted_weak = false;  // beyond it, and the plan accepts the group weak (accept_weak)
  std::vector<int> beyond;     // the parameters beyond the tolerance
  std::string fix;             // the step that would bring the worst within it, when known
};

// Whether the fit can be used, decided once, with its reasons: the model fits the data
// (consistency: the p-value, no suspect or failed step) and every parameter is known well
// enough to use (precision: each group's std within its tolerance, or accepted weak).
// `accepted` is what exit codes and exports follow: trustworthy, or not checked in a plan that
// says it accepts that.
struct Verdict {
  VerdictStatus status = VerdictStatus::kTrustworthy;
  bool accepted = true;
  bool consistent = true;
  bool precise = true;
  std::array<GroupPrecision, 3> precision{};  // gains, angles, biases (kParamBlocks' order)
  std::vector<std::string> reasons;           // why it is not trustworthy, or not checked
  std::vector<std::string> warnings;          // worth knowing, not condemning
};

struct FitReport {
  CalibrationParams params;
  Eigen::Matrix3d sensitivity = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d correction = Eigen::Matrix3d::Identity();
  ParamCovariance covariance = ParamCovariance::Zero();
  ParamVector std_error = ParamVector::Zero();
  // Half-widths of the 95 % intervals: Student's t quantile × std, on each variance's
  // degrees of freedom (`interval_dof`, Satterthwaite: how much of it rests on the estimated
  // σ_p); 1e6 for a variance known in advance, where t is the normal 1.96.
  ParamVector ci95 = ParamVector::Zero();
  ParamVector interval_dof = ParamVector::Constant(1e6);
  PlacementEstimate placement;
  BiasDriftEstimate bias_drift;
  std::vector<StepResidual> steps;
  double rms_dps = 0;    // RMS of the fitted steps' residuals, all axes
  double sigma_dps = 0;  // sqrt(Σ r² / dof)
  double chi2 = 0;
  int dof = 0;  // 3 per fitted step − parameters − 1 per variance estimated (σ_p, K)
  std::optional<double> p_value;
  std::optional<double> loo_rms_dps;
  std::optional<double> validation_rms_dps;
  std::vector<std::string> suspect_steps;
  std::optional<TemperatureBias> temperature;  // when the fit modelled b(T)
  FitMethod method = FitMethod::kLinear;
  FitLoss loss = FitLoss::kL2;
  FitTermination termination = FitTermination::kConverged;
  int evaluations = 0;
  std::string message;
  Verdict verdict;

  std::string brief_report() const;
};

}  // namespace gyrocal
