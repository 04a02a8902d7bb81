#include "core/fit/fit.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/base/distributions.hpp"
#include "core/base/text.hpp"
#include "core/base/units.hpp"
#include "core/fit/error_model.hpp"
#include "core/fit/fit_nlopt.hpp"
#include "core/fit/identifiability.hpp"
#include "core/fit/variance_component.hpp"

namespace gyrocal {

const char* to_string(FitMethod method) {
  return method == FitMethod::kLinear ? "linear" : "nlopt";
}
const char* to_string(FitLoss loss) {
  return loss == FitLoss::kL2 ? "l2" : "huber";
}

bool FitOptions::is_valid(std::string* error) const {
  auto fail = [&](const char* m) {
    if (error) *error = m;
    return false;
  };
  if (loss == FitLoss::kHuber && method != FitMethod::kNlopt)
    return fail("the Huber loss needs the nlopt method");
  if (!(huber_delta > 0)) return fail("huber_delta must be > 0");
  if (!(placement_std_deg >= 0)) return fail("placement_std_deg must be >= 0");
  if (!(shared_rate_rel_std >= 0)) return fail("shared_rate_rel_std must be >= 0");
  if (!(sem_floor_dps > 0)) return fail("sem_floor_dps must be > 0");
  if (!(suspect_sigma > 0)) return fail("suspect_sigma must be > 0");
  if (max_evaluations < 1) return fail("max_evaluations must be >= 1");
  if (min_placement_dof < 1) return fail("min_placement_dof must be >= 1");
  if (p_value_draws < 50) return fail("p_value_draws must be >= 50");
  if (!(p_value_min >= 0 && p_value_min < p_value_max && p_value_max <= 1))
    return fail("p_value_min and p_value_max must satisfy 0 <= min < max <= 1");
  return true;
}

const char* to_string(FitTermination termination) {
  switch (termination) {
    case FitTermination::kConverged:
      return "converged";
    case FitTermination::kMaxEvaluations:
      return "max evaluations";
    case FitTermination::kFailure:
      break;
  }
  return "failure";
}

const char* to_string(VerdictStatus status) {
  switch (status) {
    case VerdictStatus::kTrustworthy:
      return "trustworthy";
    case VerdictStatus::kNotTrustworthy:
      return "not trustworthy";
    case VerdictStatus::kNotChecked:
      return "not checked";
  }
  return "?";
}

std::string FitReport::brief_report() const {
  std::ostringstream s;
  s << "fit (" << to_string(method) << ", " << to_string(loss) << "): chi2 " << chi2 << " on "
    << dof << " dof";
  if (p_value) s << ", p " << *p_value;
  s << ", residual rms " << rms_dps << " dps";
  if (loo_rms_dps) s << ", leave-one-out rms " << *loo_rms_dps << " dps";
  if (validation_rms_dps) s << ", validation rms " << *validation_rms_dps << " dps";
  if (!suspect_steps.empty()) {
    s << ", suspect steps:";
    for (const auto& id : suspect_steps) s << ' ' << id;
  }
  return s.str();
}

Eigen::Matrix<double, 3, kParamCount> prediction_jacobian(const CalibrationParams& p,
                                                          const Eigen::Vector3d& w) {
  const Eigen::Matrix3d t_inv = misalignment_matrix(p.alpha_rad).inverse();
  const Eigen::Vector3d v = t_inv * w;
  const Eigen::Matrix3d k_t_inv = p.gain.asDiagonal() * t_inv;
  Eigen::Matrix<double, 3, kParamCount> j = Eigen::Matrix<double, 3, kParamCount>::Zero();
  for (int r = 0; r < 3; ++r) j(r, r) = v[r];
  // ∂T/∂α for α = (yz, zy, xz, zx, xy, yx): one entry of ±1 each, as placed in T.
  constexpr int kRow[6] = {0, 0, 1, 1, 2, 2}, kCol[6] = {1, 2, 0, 2, 0, 1};
  constexpr double kSign[6] = {-1, 1, 1, -1, -1, 1};
  for (int a = 0; a < 6; ++a) {
    Eigen::Vector3d e_v = Eigen::Vector3d::Zero();
    e_v[kRow[a]] = kSign[a] * v[kCol[a]];
    j.col(3 + a) = -k_t_inv * e_v;  // ∂T⁻¹ = −T⁻¹·∂T·T⁻¹
  }
  j.block<3, 3>(0, 9).setIdentity();
  return j;
}

namespace {

constexpr double kNormal975 = 1.959963984540054;
constexpr double kKnownDof = 1e6;  // degrees of freedom of a variance known in advance

double temperature_offset(const FitObservation& o, const FitOptions& options) {
  return options.temperature_reference_c ? o.temp_c.value_or(*options.temperature_reference_c) -
                                               *options.temperature_reference_c
                                         : 0.0;
}

int width(const FitOptions& options) {
  return options.temperature_reference_c ? 15 : 12;
}

// The regressors every axis r sees in y_r = M_r·w + b_r (+ b1_r·(T − T0)): z = (w, 1[, T − T0]),
// so that the linear β is (M row x, b_x[, b1_x], M row y, …) — core/fit/variance_component.hpp.
Eigen::VectorXd regressors(const FitObservation& o, const FitOptions& options) {
  Eigen::VectorXd z(width(options) / 3);
  z.head<3>() = o.true_rate_dps();
  z[3] = 1;
  if (options.temperature_reference_c) z[4] = temperature_offset(o, options);
  return z;
}

// A step's covariance at M (core/fit/error_model.hpp) with its regressors and reading.
VarianceBlock block_of(const FitObservation& o, const Eigen::Matrix3d& m, const FitOptions& options,
                       double lambda_now) {
  VarianceBlock b;
  b.z = regressors(o, options);
  b.y = o.mean_dps;
  const StepErrorCovariance c = step_error_covariance(
      {o.up, o.rate_about_up_dps, o.rate_std_dps, o.sem_dps}, m, options.sem_floor_dps, lambda_now);
  b.a = c.known;
  b.b = c.placement;
  return b;
}

std::vector<VarianceBlock> blocks_at(const std::vector<const FitObservation*>& obs,
                                     const Eigen::Matrix3d& m, const FitOptions& options,
                                     double lambda_now) {
  std::vector<VarianceBlock> blocks;
  blocks.reserve(obs.size());
  for (const auto* o : obs) blocks.push_back(block_of(*o, m, options, lambda_now));
  return blocks;
}

Eigen::Matrix3d covariance_of(const VarianceBlock& b, double lambda) {
  return b.a + lambda * b.b;
}

double prior_lambda(const FitOptions& options) {
  const double rad = options.placement_std_deg * kRadPerDeg;
  return rad * rad;
}

// Why σ_p cannot be estimated from these steps, or nothing when it can.
std::optional<std::string> why_placement_not_estimated(
    const std::vector<const FitObservation*>& obs, const FitOptions& options) {
  if (!options.estimate_placement) return "the fit was told to use the plan's figure";
  if (std::none_of(obs.begin(), obs.end(),
                   [](const FitObservation* o) { return o->rate_about_up_dps != 0; }))
    return "no fitted step turns, so none feels it";
  const int dof = 3 * static_cast<int>(obs.size()) - width(options) - 1;
  if (dof < options.min_placement_dof)
    return strf("%d degrees of freedom would remain to estimate it from (it needs %d)",
                std::max(dof, 0), options.min_placement_dof);
  return std::nullopt;
}

struct LinearSolution {
  Eigen::Matrix3d m = Eigen::Matrix3d::Identity();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  Eigen::Vector3d b1 = Eigen::Vector3d::Zero();  // bias per °C, when modelled
  VarianceFit vc;
};

// Generalised least squares with σ_p estimated (or given), Σ evaluated at each solution's M
// until M stops moving: Σ depends on M only through its small rate terms, so three or four
// passes reach round-off.
LinearSolution linear_fit(const std::vector<const FitObservation*>& obs, const FitOptions& options,
                          bool estimate, double lambda_start) {
  LinearSolution s;
  double lambda = lambda_start;
  for (int pass = 0; pass < 8; ++pass) {
    const double lambda_used = lambda;
    const auto blocks = blocks_at(obs, s.m, options, lambda);
    s.vc = estimate ? fit_variance_component(blocks, lambda) : solve_gls_at(blocks, lambda);
    if (!s.vc.ok) return s;
    lambda = s.vc.lambda;
    const int q = width(options) / 3;
    Eigen::Matrix3d m;
    for (int r = 0; r < 3; ++r) {
      m.row(r) = s.vc.beta.segment<3>(q * r).transpose();
      s.b[r] = s.vc.beta[q * r + 3];
      if (options.temperature_reference_c) s.b1[r] = s.vc.beta[q * r + 4];
    }
    const double moved = (m - s.m).cwiseAbs().maxCoeff();
    const double lambda_moved = std::abs(lambda - lambda_used);
    s.m = m;
    if (moved < 1e-14 && lambda_moved <= 1e-9 * lambda) break;
  }
  return s;
}

Eigen::Matrix3d whitener_of(const Eigen::Matrix3d& cov) {
  return cov.llt().matrixL().solve(Eigen::Matrix3d::Identity());
}

// ∂(prediction)/∂(θ[, b1]) for one step: prediction_jacobian plus the temperature columns.
Eigen::MatrixXd full_jacobian(const CalibrationParams& p, const FitObservation& o,
                              const FitOptions& options) {
  Eigen::MatrixXd j = Eigen::MatrixXd::Zero(3, width(options));
  j.leftCols<kParamCount>() = prediction_jacobian(p, o.true_rate_dps());
  if (options.temperature_reference_c)
    j.rightCols<3>() = Eigen::Matrix3d::Identity() * temperature_offset(o, options);
  return j;
}

std::vector<Eigen::Vector3d> true_rates(const std::vector<const FitObservation*>& obs) {
  std::vector<Eigen::Vector3d> w;
  for (const auto* o : obs) w.push_back(o->true_rate_dps());
  return w;
}

bool identifiable_with_dof(const std::vector<const FitObservation*>& obs,
                           const FitOptions& options) {
  if (!(3 * static_cast<int>(obs.size()) > width(options) &&
        check_identifiability(true_rates(obs)).complete))
    return false;
  if (!options.temperature_reference_c) return true;
  // b1 needs the temperature to vary among these steps.
  double lo = 1e300, hi = -1e300;
  for (const auto* o : obs) {
    lo = std::min(lo, temperature_offset(*o, options));
    hi = std::max(hi, temperature_offset(*o, options));
  }
  return hi - lo > 1e-6;
}

// Prediction for a left-out step from a fit of the others (σ_p re-estimated from them), and
// its standard errors: the step's own noise plus the prediction's.
struct Prediction {
  Eigen::Vector3d residual;
  Eigen::Vector3d z;
};

Prediction predict_left_out(const FitObservation& left_out,
                            const std::vector<const FitObservation*>& others,
                            const Eigen::Matrix3d& m_full, const FitOptions& options,
                            double lambda_start) {
  const auto blocks = blocks_at(others, m_full, options, lambda_start);
  const VarianceFit vc = why_placement_not_estimated(others, options)
                             ? solve_gls_at(blocks, prior_lambda(options))
                             : fit_variance_component(blocks, lambda_start);
  const VarianceBlock b = block_of(left_out, m_full, options, vc.lambda);
  Prediction p;
  const Eigen::MatrixXd x = block_regressor(b);
  p.residual = b.y - x * vc.beta;
  const Eigen::Matrix3d cov = covariance_of(b, vc.lambda) + x * vc.beta_cov * x.transpose();
  p.z = p.residual.cwiseQuotient(cov.diagonal().cwiseSqrt());
  return p;
}

std::vector<const FitObservation*> without(const std::vector<const FitObservation*>& obs,
                                           size_t skip) {
  std::vector<const FitObservation*> rest;
  for (size_t i = 0; i < obs.size(); ++i)
    if (i != skip) rest.push_back(obs[i]);
  return rest;
}

struct Suspect {
  std::string step_id;
  double z;
};

// Worst leave-one-out step first, removed, then the next among the rest: a single bad step
// distorts every fit it is in, so judging all steps against fits that contain it would flag
// good steps too. `first_round` holds each step's largest |z| left out of all the others (the
// fit's own leave-one-out, computed once), or nothing where it cannot be left out.
std::vector<Suspect> find_suspects(std::vector<const FitObservation*> obs,
                                   const Eigen::Matrix3d& m_full, const FitOptions& options,
                                   double lambda_start,
                                   const std::vector<std::optional<double>>& first_round) {
  std::vector<Suspect> suspects;
  for (bool first = true; obs.size() > 1; first = false) {
    double worst = 0;
    size_t worst_index = obs.size();
    for (size_t i = 0; i < obs.size(); ++i) {
      std::optional<double> z;
      if (first) {
        z = first_round[i];
      } else if (const auto rest = without(obs, i); identifiable_with_dof(rest, options)) {
        z = predict_left_out(*obs[i], rest, m_full, options, lambda_start).z.cwiseAbs().maxCoeff();
      }
      if (!z) continue;
      if (*z > worst) {
        worst = *z;
        worst_index = i;
      }
    }
    if (worst_index == obs.size() || worst <= options.suspect_sigma) break;
    suspects.push_back({obs[worst_index]->step_id, worst});
    obs = without(obs, worst_index);
  }
  return suspects;
}

double rms(const std::vector<Eigen::Vector3d>& residuals) {
  if (residuals.empty()) return 0;
  double sum = 0;
  for (const auto& r : residuals) sum += r.squaredNorm();
  return std::sqrt(sum / (3.0 * static_cast<double>(residuals.size())));
}

// A group's standard errors against its tolerance, and the step that would fix the worst.
GroupPrecision group_precision(ParamBlock block, const FitReport& report,
                               const FitOptions& options) {
  const ParamVector& std = report.std;
  GroupPrecision p;
  p.group = block;
  p.tolerance = options.tolerances.tolerance(block);
  p.worst = worst_in_block(std, block);
  for (int k = block_first(block); k < block_first(block) + block_size(block); ++k)
    if (!(std[k] <= p.tolerance)) p.beyond.push_back(k);
  p.worst_std = std[p.worst];
  p.ok = p.beyond.empty();
  p.accepted_weak = !p.ok && options.tolerances.accepts_weak(block);
  if (!p.ok && options.precision_fix) p.fix = options.precision_fix(p.worst, report);
  return p;
}

// "biases beyond their tolerance: bias bx ±0.26 °/s, bias by ±0.25 °/s > 0.02 °/s
// (fit.max_bias_std_dps); add …".
std::string precision_text(const GroupPrecision& p, const ParamVector& std) {
  static constexpr const char* kKeys[] = {"max_gain_std", "max_alpha_std_rad", "max_bias_std_dps"};
  std::string list;
  for (const int k : p.beyond)
    list += strf("%s%s ±%s", list.empty() ? "" : ", ",
                 std::string(kParamNames.at(static_cast<size_t>(k))).c_str(),
                 param_figure(k, std[k]).c_str());
  std::string text =
      strf("%s beyond their tolerance: %s > %s (fit.%s)", plural_name(p.group), list.c_str(),
           param_figure(p.worst, p.tolerance).c_str(), kKeys[static_cast<int>(p.group)]);
  if (!p.fix.empty()) text += "; " + p.fix;
  return text;
}

// An angle or a bias whose std exceeds its own magnitude, though within tolerance: consistent
// with zero, still worth applying (its value is the best estimate).
void add_consistent_with_zero(const FitReport& report, Verdict& v) {
  const ParamVector value = report.params.to_vector();
  for (int k = block_first(ParamBlock::kAlpha); k < kParamCount; ++k)
    if (report.std[k] > std::abs(value[k]) &&
        report.std[k] <= v.precision.at(static_cast<size_t>(param_block(k))).tolerance)
      v.warnings.push_back(strf("%s is %+.2g ± %s: consistent with zero, applied as fitted",
                                std::string(kParamNames.at(static_cast<size_t>(k))).c_str(),
                                value[k], param_figure(k, report.std[k]).c_str()));
}

// The verdict: not trustworthy when anything condemns the fit or a group is beyond its
// tolerance, not checked when nothing could check it, trustworthy otherwise.
Verdict decide_verdict(const FitReport& report, const std::vector<Suspect>& loo_suspects,
                       const std::vector<std::string>& chi2_suspects, size_t fitted,
                       const FitOptions& options) {
  std::vector<std::string> condemn, unchecked;
  if (report.termination == FitTermination::kMaxEvaluations)
    condemn.push_back(
        strf("NLopt stopped at its evaluation limit (%d) before converging", report.evaluations));
  for (const std::string& id : options.failed_steps)
    condemn.push_back("step " + id + " failed its live checks and was left out of the fit");
  if (report.p_value && *report.p_value < options.p_value_min)
    condemn.push_back(
        strf("chi2 %.2f on %d dof, p-value %.3g below p_value_min %.3g: the "
             "residuals are larger than the noise explains",
             report.chi2, report.dof, *report.p_value, options.p_value_min));
  for (const Suspect& s : loo_suspects)
    condemn.push_back(
        strf("step %s: its leave-one-out residual is %.1f standard errors "
             "(suspect_sigma %.3g)",
             s.step_id.c_str(), s.z, options.suspect_sigma));
  for (const std::string& id : chi2_suspects)
    condemn.push_back("step " + id + " carries more than half of a failing chi2");
  if (report.dof <= 0)
    unchecked.push_back(
        strf("%zu fitted steps give %zu equations for %zu unknowns: no degree "
             "of freedom is left to check the fit (add steps)",
             fitted, 3 * fitted, 3 * fitted - static_cast<size_t>(report.dof)));
  else if (!report.loo_rms_dps)
    unchecked.push_back(
        "no step can be left out with the rest still determining every parameter: "
        "leave-one-out cannot check the fit (add steps)");

  Verdict v;
  v.consistent = condemn.empty();
  std::vector<std::string> imprecise;
  for (size_t g = 0; g < kParamBlocks.size(); ++g) {
    v.precision[g] = group_precision(kParamBlocks[g], report, options);
    const GroupPrecision& p = v.precision.at(g);
    if (p.ok) continue;
    if (p.accepted_weak)
      v.warnings.push_back(precision_text(p, report.std) +
                           strf("; accepted weak by the plan (fit.accept_weak): its exports "
                                "mark the %s weak",
                                plural_name(p.group)));
    else
      imprecise.push_back(
          precision_text(p, report.std) +
          strf("; or accept them weak: fit.accept_weak = [\"%s\"]", to_string(p.group)));
  }
  v.precise = imprecise.empty();
  v.status = !condemn.empty() || !imprecise.empty() ? VerdictStatus::kNotTrustworthy
             : !unchecked.empty()                   ? VerdictStatus::kNotChecked
                                                    : VerdictStatus::kTrustworthy;
  v.accepted = v.status == VerdictStatus::kTrustworthy ||
               (v.status == VerdictStatus::kNotChecked && options.accept_unchecked);
  v.reasons = condemn;
  v.reasons.insert(v.reasons.end(), imprecise.begin(), imprecise.end());
  v.reasons.insert(v.reasons.end(), unchecked.begin(), unchecked.end());
  add_consistent_with_zero(report, v);
  if (report.p_value && *report.p_value > options.p_value_max)
    v.warnings.push_back(
        strf("p-value %.3g above p_value_max %.3g: the residuals are smaller "
             "than the stated noise explains (the capture noise is over-stated)",
             *report.p_value, options.p_value_max));
  if (!report.placement.estimated && !report.placement.note.empty())
    v.warnings.push_back(strf("placement error: the plan's %.3g deg was used, not estimated: %s",
                              report.placement.prior_deg, report.placement.note.c_str()));
  return v;
}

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

// σ_p as the report gives it: estimated with its standard error, or the prior and why.
PlacementEstimate placement_of(const VarianceFit& vc,
                               const std::optional<std::string>& not_estimated,
                               const FitOptions& options) {
  PlacementEstimate p;
  const double lambda = vc.lambda;
  p.prior_deg = options.placement_std_deg;
  p.estimated = !not_estimated;
  p.std_deg = std::sqrt(lambda) / kRadPerDeg;
  if (not_estimated) {
    p.note = *not_estimated;
  } else {
    // λ ± its standard error mapped to σ_p: the delta method away from 0, finite at 0.
    const double sd = vc.lambda_std;
    p.std_std_deg =
        0.5 * (std::sqrt(lambda + sd) - std::sqrt(std::max(0.0, lambda - sd))) / kRadPerDeg;
  }
  return p;
}

// The model's prediction for an observation, with the temperature term when there is one.
struct Predictor {
  Eigen::Vector3d b1;
  const FitOptions& options;
  Eigen::Vector3d operator()(const CalibrationParams& p, const FitObservation& o) const {
    return apply_model(p, o.true_rate_dps()) + b1 * temperature_offset(o, options);
  }
};

// The NLopt refinement of the closed form's θ, with Σ fixed at the closed form's M and λ.
Status refine_nlopt(const std::vector<const FitObservation*>& fitted, const LinearSolution& linear,
                    const FitOptions& options, CalibrationParams& params, FitReport& report) {
  const double lambda = linear.vc.lambda;
  const auto blocks = blocks_at(fitted, linear.m, options, lambda);
  std::vector<detail::WhitenedObservation> wobs;
  for (size_t i = 0; i < fitted.size(); ++i)
    wobs.push_back({fitted[i]->true_rate_dps(),
                    fitted[i]->mean_dps - linear.b1 * temperature_offset(*fitted[i], options),
                    whitener_of(covariance_of(blocks[i], lambda))});
  const ParamVector start =
      options.nlopt_seed_identity ? CalibrationParams::identity().to_vector() : params.to_vector();
  const detail::NloptOutcome refined = detail::refine_with_nlopt(wobs, start, options);
  params = CalibrationParams::from_vector(refined.theta);
  report.termination = refined.termination;
  report.evaluations = refined.evaluations;
  report.message = refined.message;
  if (refined.termination == FitTermination::kFailure)
    return Error{ErrorCode::kSolver, refined.message};
  return ok_status();
}

// The fitted steps' residuals at the final θ, whitened by one Σ at the final M, and the
// matrices the covariance needs: H = Σ JᵀWBWJ and G = Σ JᵀWBWBWJ, how the solution moves with
// σ_p² (parameter_covariance). Each step's residual goes into the report, with χ².
struct WhitenedSystem {
  Eigen::MatrixXd j;  // W·J, stacked
  Eigen::VectorXd r;  // W·(y − prediction), stacked
  Eigen::MatrixXd h, g;
  std::vector<Eigen::Vector3d> residuals;
};

WhitenedSystem whitened_system(const std::vector<const FitObservation*>& fitted,
                               const std::vector<VarianceBlock>& blocks, double lambda,
                               const Predictor& predict, const FitOptions& options,
                               FitReport& report) {
  const CalibrationParams& params = report.params;
  const int n_params = width(options);
  const auto rows = static_cast<Eigen::Index>(3 * fitted.size());
  WhitenedSystem s{Eigen::MatrixXd(rows, n_params),
                   Eigen::VectorXd(rows),
                   Eigen::MatrixXd::Zero(n_params, n_params),
                   Eigen::MatrixXd::Zero(n_params, n_params),
                   {}};
  for (size_t i = 0; i < fitted.size(); ++i) {
    const FitObservation& o = *fitted[i];
    StepResidual sr;
    sr.step_id = o.step_id;
    sr.role = o.role;
    sr.residual_dps = o.mean_dps - predict(params, o);
    const Eigen::Matrix3d cov = covariance_of(blocks[i], lambda);
    sr.sigma_dps = cov.diagonal().cwiseSqrt();
    const Eigen::Matrix3d w = whitener_of(cov);
    const Eigen::Vector3d z = w * sr.residual_dps;
    sr.chi2 = z.squaredNorm();
    report.chi2 += sr.chi2;
    const Eigen::MatrixXd j = full_jacobian(params, o, options);
    const auto at = static_cast<Eigen::Index>(3 * i);
    s.j.middleRows<3>(at) = w * j;
    const Eigen::Matrix3d w_full = w.transpose() * w;  // Σ_i⁻¹
    const Eigen::Matrix3d wbw = w_full * blocks[i].b * w_full;
    s.h += j.transpose() * wbw * j;
    s.g += j.transpose() * (wbw * blocks[i].b * w_full) * j;
    s.r.segment<3>(at) = z;
    s.residuals.push_back(sr.residual_dps);
    report.steps.push_back(sr);
  }
  return s;
}

// Degrees of freedom, RMS, p-value (χ², or the variance component's when σ_p was estimated)
// and the residuals' σ.
void add_goodness_of_fit(const WhitenedSystem& system, const std::vector<VarianceBlock>& blocks,
                         double lambda, const FitOptions& options, FitReport& report) {
  report.dof =
      static_cast<int>(system.r.size()) - width(options) - (report.placement.estimated ? 1 : 0);
  report.rms_dps = rms(system.residuals);
  if (report.dof <= 0) return;
  if (report.placement.estimated) {
    report.p_value = variance_component_p_value(blocks, lambda, report.chi2, options.p_value_draws);
  } else {
    report.p_value = chi_square_p_value(report.chi2, report.dof);
  }
  double sum2 = 0;
  for (const auto& r : system.residuals) sum2 += r.squaredNorm();
  report.sigma_dps = std::sqrt(sum2 / report.dof);
}

// The covariance of θ[, b1]: F⁻¹ for L2, the sandwich for Huber, plus the correction for σ_p²
// being estimated. `dvar_dlambda` gets how each variance moves with λ (for the intervals).
Eigen::MatrixXd parameter_covariance(const WhitenedSystem& system, const Eigen::MatrixXd& f_inv,
                                     double var_lambda, bool placement_estimated,
                                     const FitOptions& options, Eigen::VectorXd& dvar_dlambda) {
  const Eigen::Index rows = system.r.size();
  const int n_params = width(options);
  Eigen::MatrixXd covariance = f_inv;
  if (options.loss == FitLoss::kHuber) {
    // The sandwich: H = Jᵀψ′J (the curvature the Huber loss has) and Jᵀψ²J (the spread its
    // bounded score has), with the small-sample factor N/(N − p).
    Eigen::VectorXd psi(rows), psi_prime(rows);
    for (Eigen::Index r = 0; r < rows; ++r) {
      const double z = system.r[r];
      psi[r] = std::clamp(z, -options.huber_delta, options.huber_delta);
      psi_prime[r] = std::abs(z) <= options.huber_delta ? 1.0 : 0.0;
    }
    const Eigen::MatrixXd h_inv =
        inverse_normal_matrix(psi_prime.cwiseSqrt().asDiagonal() * system.j);
    const Eigen::MatrixXd jp = psi.asDiagonal() * system.j;
    const double small_sample = static_cast<double>(rows) / std::max<double>(1, rows - n_params);
    covariance = small_sample * h_inv * (jp.transpose() * jp) * h_inv;
  }
  // How each variance moves with λ, for the intervals' degrees of freedom: ∂F⁻¹/∂λ = F⁻¹HF⁻¹.
  dvar_dlambda = Eigen::VectorXd::Zero(n_params);
  if (placement_estimated) {
    // σ_p² is estimated, not known: the solution moves with it by ∂θ/∂λ = −F⁻¹JᵀWBPy, which
    // adds var(λ)·F⁻¹(G − H·F⁻¹·H)F⁻¹ to the covariance (Kackar and Harville's correction; F⁻¹
    // the L2 covariance). Without it the intervals of a crooked fixture are too narrow.
    covariance += var_lambda * f_inv * (system.g - system.h * f_inv * system.h) * f_inv;
    dvar_dlambda = (f_inv * system.h * f_inv).diagonal();
  }
  return covariance;
}

// The 95 % intervals: Student's t on each variance's own degrees of freedom (Satterthwaite,
// ν = 2·var² / var(var), var(var) from λ's); the normal quantile when the variance was known.
// ν is the plug-in variance's, F⁻¹: the Kackar–Harville term is not a function of λ that
// its own spread propagates through, and counting it would claim dof that λ does not have.
void add_intervals(const Eigen::MatrixXd& f_inv, const Eigen::VectorXd& dvar_dlambda,
                   double var_lambda, FitReport& report) {
  for (int k = 0; k < kParamCount; ++k) {
    const double var = f_inv(k, k);
    const double var_of_var = dvar_dlambda[k] * dvar_dlambda[k] * var_lambda;
    report.interval_dof[k] =
        var_of_var > 0 ? std::min(kKnownDof, 2 * var * var / var_of_var) : kKnownDof;
    report.ci95[k] =
        (report.interval_dof[k] >= kKnownDof ? kNormal975
                                             : student_t_quantile(0.975, report.interval_dof[k])) *
        report.std[k];
  }
}

// The steps that condemn the fit: by leave-one-out, and by carrying most of a failing χ².
struct FitSuspects {
  std::vector<Suspect> loo;
  std::vector<std::string> chi2;
};

// Leave-one-out predictions of every fitted step that the others can still determine, the
// suspects they point at, and the steps that carry most of a failing χ² even when their
// neighbours mask them.
FitSuspects add_leave_one_out(const std::vector<const FitObservation*>& fitted, double lambda,
                              const FitOptions& options, FitReport& report) {
  std::vector<Eigen::Vector3d> loo;
  std::vector<std::optional<double>> loo_max_z(fitted.size());
  for (size_t i = 0; i < fitted.size(); ++i) {
    const auto rest = without(fitted, i);
    if (!identifiable_with_dof(rest, options)) continue;
    const Prediction p = predict_left_out(*fitted[i], rest, report.sensitivity, options, lambda);
    report.steps[i].loo_residual_dps = p.residual;
    report.steps[i].loo_z = p.z;
    loo_max_z[i] = p.z.cwiseAbs().maxCoeff();
    loo.push_back(p.residual);
  }
  if (!loo.empty()) report.loo_rms_dps = rms(loo);
  FitSuspects suspects;
  suspects.loo = find_suspects(fitted, report.sensitivity, options, lambda, loo_max_z);
  for (const Suspect& s : suspects.loo) report.suspect_steps.push_back(s.step_id);
  if (report.p_value && *report.p_value < options.p_value_min) {
    for (const StepResidual& sr : report.steps)
      if (sr.chi2 > 0.5 * report.chi2 &&
          std::find(report.suspect_steps.begin(), report.suspect_steps.end(), sr.step_id) ==
              report.suspect_steps.end()) {
        report.suspect_steps.push_back(sr.step_id);
        suspects.chi2.push_back(sr.step_id);
      }
  }
  return suspects;
}

// Held-out validation: the honest error of the calibration on data it never saw, judged
// against the step's own noise plus the calibration's uncertainty at its rate.
void add_validation(const std::vector<const FitObservation*>& validated, double lambda,
                    const Predictor& predict, const Eigen::MatrixXd& covariance,
                    const FitOptions& options, FitReport& report) {
  std::vector<Eigen::Vector3d> validation;
  for (const auto* o : validated) {
    StepResidual sr;
    sr.step_id = o->step_id;
    sr.role = o->role;
    sr.residual_dps = o->mean_dps - predict(report.params, *o);
    const Eigen::MatrixXd j = full_jacobian(report.params, *o, options);
    const Eigen::Matrix3d cov =
        covariance_of(block_of(*o, report.sensitivity, options, lambda), lambda) +
        j * covariance * j.transpose();
    sr.sigma_dps = cov.diagonal().cwiseSqrt();
    sr.chi2 = (whitener_of(cov) * sr.residual_dps).squaredNorm();
    sr.validation_z = sr.residual_dps.cwiseQuotient(sr.sigma_dps);
    validation.push_back(sr.residual_dps);
    report.steps.push_back(sr);
  }
  if (!validation.empty()) report.validation_rms_dps = rms(validation);
}

}  // namespace

Result<FitReport> fit_calibration(const std::vector<FitObservation>& observations,
                                  const FitOptions& options) {
  std::string why;
  if (!options.is_valid(&why)) return bad_input("fit options: " + why);
  auto inputs = fit_inputs(observations, options);
  if (!inputs) return inputs.error();
  const std::vector<const FitObservation*>& fitted = inputs->fitted;

  // The closed form, with σ_p estimated or given; NLopt refines θ from it when asked.
  FitReport report;
  report.method = options.method;
  report.loss = options.loss;
  const std::optional<std::string> not_estimated = why_placement_not_estimated(fitted, options);
  const LinearSolution linear = linear_fit(fitted, options, !not_estimated, prior_lambda(options));
  if (!linear.vc.ok)
    return bad_input("the steps' covariances are singular: a step has no capture noise");
  const double lambda = linear.vc.lambda;
  report.placement = placement_of(linear.vc, not_estimated, options);
  CalibrationParams params = decompose_sensitivity(linear.m, linear.b);
  report.message = "closed-form generalised least squares";
  if (options.method == FitMethod::kNlopt) {
    Status refined = refine_nlopt(fitted, linear, options, params, report);
    if (!refined) return refined.error();
  }
  report.params = params;
  report.sensitivity = sensitivity_matrix(params);
  report.correction = correction_matrix(params);

  // One Σ, at the final M, for the residuals' σ and χ², the covariance and leave-one-out.
  const Predictor predict{linear.b1, options};
  const std::vector<VarianceBlock> blocks = blocks_at(fitted, report.sensitivity, options, lambda);
  const WhitenedSystem system = whitened_system(fitted, blocks, lambda, predict, options, report);
  add_goodness_of_fit(system, blocks, lambda, options, report);

  const Eigen::MatrixXd f_inv = inverse_normal_matrix(system.j);  // the L2 covariance
  const double var_lambda = linear.vc.lambda_std * linear.vc.lambda_std;
  Eigen::VectorXd dvar_dlambda;
  const Eigen::MatrixXd covariance = parameter_covariance(
      system, f_inv, var_lambda, report.placement.estimated, options, dvar_dlambda);
  report.covariance = covariance.topLeftCorner<kParamCount, kParamCount>();
  if (options.temperature_reference_c) {
    report.temperature =
        TemperatureBias{*options.temperature_reference_c, linear.b1,
                        covariance.bottomRightCorner<3, 3>().diagonal().cwiseSqrt()};
  }
  const double s2 = options.shared_rate_rel_std * options.shared_rate_rel_std;
  report.covariance.block<3, 3>(0, 0) += s2 * params.gain * params.gain.transpose();
  report.std = report.covariance.diagonal().cwiseSqrt();
  add_intervals(f_inv, dvar_dlambda, var_lambda, report);

  const FitSuspects suspects = add_leave_one_out(fitted, lambda, options, report);
  add_validation(inputs->validated, lambda, predict, covariance, options, report);
  for (const std::string& id : options.failed_steps) report.suspect_steps.push_back(id);
  report.verdict = decide_verdict(report, suspects.loo, suspects.chi2, fitted.size(), options);
  return report;
}

}  // namespace gyrocal
