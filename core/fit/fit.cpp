#include "core/fit/fit.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <optional>
#include <random>
#include <sstream>

#include "core/base/distributions.hpp"
#include "core/base/temperature_span.hpp"
#include "core/base/text.hpp"
#include "core/base/units.hpp"
#include "core/fit/bias_drift.hpp"
#include "core/fit/dense_reml.hpp"
#include "core/fit/error_model.hpp"
#include "core/fit/fit_nlopt.hpp"
#include "core/fit/gyro_covariance.hpp"
#include "core/fit/gyro_left_out.hpp"
#include "core/fit/gyro_p_value.hpp"
#include "core/fit/gyro_system.hpp"
#include "core/fit/identifiability.hpp"
#include "core/fit/tilt_draw.hpp"
#include "core/fit/variance_component.hpp"
#include "core/fit/verdict.hpp"

namespace gyrocal {

using namespace gyro_fit;

namespace {

// The observations split into the fitted and the held-out ones, refused when they cannot make
// a fit: a non-finite figure, a missing temperature the model needs, a plan that leaves a
// parameter undetermined.
struct FitInputs {
  std::vector<const FitObservation*> fitted, validated;
};

Result<FitInputs> fit_inputs(const std::vector<FitObservation>& observations,
                             const FitOptions& options) {
  FitInputs in;
  for (const auto& o : observations) {
    if (!o.mean_dps.allFinite() || !o.sem_dps.allFinite() || !std::isfinite(o.rate_about_up_dps))
      return bad_input("step '" + o.step_id +
                       "' has a non-finite mean, standard error or reference rate");
    if ((o.start_s && !std::isfinite(*o.start_s)) || !std::isfinite(o.duration_s))
      return bad_input("step '" + o.step_id + "' has a non-finite start time or duration");
    (o.role == StepRole::kValidate ? in.validated : in.fitted).push_back(&o);
  }
  if (options.temperature_reference_c)
    for (const auto* o : in.fitted)
      if (!o->temp_c)
        return bad_input("step '" + o->step_id +
                         "' has no temperature, but the fit models the bias against it");
  const Identifiability id = check_identifiability(true_rates(in.fitted));
  if (!id.complete) {
    std::string names;
    for (const auto& n : id.unidentified) names += (names.empty() ? "" : ", ") + n;
    return Error{ErrorCode::kUnidentified,
                 "the plan cannot identify " + names + ": " + id.explanation};
  }
  return in;
}

// A variance's standard deviation ± its standard error mapped through the square root: the
// delta method away from 0, finite at 0.
double root_std(double variance, double variance_std) {
  return 0.5 *
         (std::sqrt(variance + variance_std) - std::sqrt(std::max(0.0, variance - variance_std)));
}

// σ_p as the report gives it: estimated with its standard error, or the prior and why.
PlacementEstimate placement_of(const Components& k, const Estimated& e, const FitOptions& options) {
  PlacementEstimate p;
  p.prior_deg = options.placement_std_deg;
  p.estimated = k.lambda_estimated;
  p.std_deg = std::sqrt(k.lambda) / kRadPerDeg;
  if (!p.estimated) {
    p.note = e.placement_note.value_or("");
  } else {
    p.std_std_deg = root_std(k.lambda, std::sqrt(std::max(0.0, k.cov(0, 0)))) / kRadPerDeg;
  }
  return p;
}

// K as the report gives it.
BiasDriftEstimate bias_drift_of(const Components& k, const Estimated& e, const DriftModel& drift) {
  BiasDriftEstimate b;
  b.modelled = drift.modelled;
  b.estimated = k.mu_estimated;
  b.rw_dps_per_sqrt_s = std::sqrt(k.mu);
  if (b.estimated)
    b.rw_std_dps_per_sqrt_s = root_std(k.mu, std::sqrt(std::max(0.0, k.cov(1, 1))));
  else
    b.note = e.drift_note.value_or("");
  return b;
}

// The NLopt refinement of the closed form's θ, with Σ fixed at the closed form's M, λ and μ.
Status refine_nlopt(const std::vector<const FitObservation*>& fitted, const LinearSolution& linear,
                    const FitOptions& options, const DriftModel& drift, CalibrationParams& params,
                    FitReport& report) {
  const Stacked st = stacked_at(fitted, linear.m, options, linear.gls.k.lambda, drift);
  detail::WhitenedSteps steps;
  steps.mean_dps.resize(st.y.size());
  for (size_t i = 0; i < fitted.size(); ++i) {
    steps.true_rate_dps.push_back(fitted[i]->true_rate_dps());
    steps.mean_dps.segment<3>(static_cast<Eigen::Index>(3 * i)) =
        fitted[i]->mean_dps - linear.b1 * temperature_offset(*fitted[i], options);
  }
  steps.whitener = whitener_of(st.covariance(linear.gls.k));
  const ParamVector start =
      options.nlopt_seed_identity ? CalibrationParams::identity().to_vector() : params.to_vector();
  const detail::NloptOutcome refined = detail::refine_with_nlopt(steps, start, options);
  params = CalibrationParams::from_vector(refined.theta);
  report.termination = refined.termination;
  report.evaluations = refined.evaluations;
  report.message = refined.message;
  if (refined.termination == FitTermination::kFailure)
    return Error{ErrorCode::kSolver, refined.message};
  return ok_status();
}

}  // namespace

Result<FitReport> fit_calibration(const std::vector<FitObservation>& observations,
                                  const FitOptions& options) {
  if (Status valid = validate_fit_options(options); !valid) return valid.error();
  auto inputs = fit_inputs(observations, options);
  if (!inputs) return inputs.error();
  const std::vector<const FitObservation*>& fitted = inputs->fitted;

  // The closed form, with σ_p and K estimated or given; NLopt refines θ from it when asked.
  FitReport report;
  report.method = options.method;
  report.loss = options.loss;
  const DriftModel drift = drift_model(observations, options);
  const Estimated estimated = what_is_estimated(fitted, options, drift);
  const LinearSolution linear =
      linear_fit(fitted, options, drift, starting_components(estimated, options));
  if (!linear.gls.ok)
    return bad_input("the steps' covariances are singular: a step has no capture noise");
  const Components& k = linear.gls.k;
  // The tilt shortens every rotating step's rate along u by σ_p² on average (error_model.hpp):
  // left in, the shortening would go into the gains (0.28 of their std at a 0.3° fixture, with a
  // magnetometer). Once this solution gives σ_p², the steps are fitted again with their true
  // rates scaled by E[cos θ] = 1 − σ_p².
  const bool scaled = std::any_of(observations.begin(), observations.end(),
                                  [](const FitObservation& o) { return o.tilt_scale != 1; });
  if (!scaled && k.lambda > 0 && k.lambda < 0.5) {
    std::vector<FitObservation> tilted = observations;
    for (FitObservation& o : tilted) o.tilt_scale = 1 - k.lambda;
    return fit_calibration(tilted, options);
  }
  report.placement = placement_of(k, estimated, options);
  report.bias_drift = bias_drift_of(k, estimated, drift);
  CalibrationParams params = decompose_sensitivity(linear.m, linear.b);
  report.message = "closed-form generalised least squares";
  if (options.method == FitMethod::kNlopt) {
    GYROCAL_TRY(refine_nlopt(fitted, linear, options, drift, params, report));
  }
  report.params = params;
  report.sensitivity = sensitivity_matrix(params);
  report.correction = correction_matrix(params);

  // One Σ, at the final M, for the residuals' σ and χ², the covariance and leave-one-out.
  const Predictor predict{linear.b1, options};
  const WhitenedSystem system = whitened_system(fitted, drift, k, predict, options, report);
  add_goodness_of_fit(fitted, system, drift, k, options, report);

  const Eigen::MatrixXd f_inv = inverse_normal_matrix(system.j);  // the L2 covariance
  VarianceSlopes slopes;
  const Eigen::MatrixXd covariance = parameter_covariance(system, f_inv, k, options, slopes);
  report.covariance = covariance.topLeftCorner<kParamCount, kParamCount>();
  if (options.temperature_reference_c) {
    report.temperature =
        TemperatureBias{*options.temperature_reference_c, linear.b1,
                        covariance.bottomRightCorner<3, 3>().diagonal().cwiseSqrt()};
  }
  // The gains scale with the rates, so the shared rpm error is theirs too. (σ̂_p²'s error in
  // the rates' 1 − σ̂_p² is not added: σ̂_p² follows the tilts this session's steps had, and so
  // the shortening their readings really have, more closely than its standard error says.)
  const double s2 = options.shared_rate_rel_std * options.shared_rate_rel_std;
  report.covariance.block<3, 3>(0, 0) += s2 * params.gain * params.gain.transpose();
  report.std_error = report.covariance.diagonal().cwiseSqrt();
  // The intervals' degrees of freedom are σ_p²'s. K² sits at its bound 0 in many fits, where a
  // bias's variance rises steeply with it and then saturates (the static windows pin the bias
  // however large the walk): Satterthwaite's linear spread would put the bias's degrees of
  // freedom near 0 and its interval at millions of °/s. K²'s spread is in the variance itself
  // (Kackar–Harville, above); with it, 1000 whole runs with the bias walking at 2e-4 and at
  // 8.7e-4 °/s/√s cover 95 ± 2.5 % per group (docs/model.md).
  slopes[1].setZero();
  add_intervals(f_inv, slopes, k, report);

  const FitSuspects suspects = add_leave_one_out(fitted, drift, k, options, report);
  add_validation(fitted, inputs->validated, system, drift, k, predict, covariance, options, report);
  for (const std::string& id : options.failed_steps) report.suspect_steps.push_back(id);
  report.verdict = decide_verdict(report, suspects.loo, suspects.chi2, fitted.size(), options);
  return report;
}

}  // namespace gyrocal
