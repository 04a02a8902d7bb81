#include "core/design/plan_advisor.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <map>

#include "core/base/text.hpp"
#include "core/base/units.hpp"
#include "core/fit/error_model.hpp"
#include "core/fit/fit.hpp"
#include "core/fit/identifiability.hpp"
#include "core/model/geometry.hpp"

namespace gyrocal {

namespace {

bool fitted(const Plan& plan, const Step& step) {
  return step.role == StepRole::kCalibrate ||
         (step.role == StepRole::kStatic && plan.fit.use_static);
}

// The information one step adds, Jᵀ Σ⁻¹ J at the nominal sensor (M = I), Σ the fit's error
// model (core/fit/error_model.hpp) at the assumed noise, reference error and placement.
ParamCovariance step_information(const Plan& plan, const Step& step, const PredictionInputs& in) {
  const Eigen::Vector3d u = up_axis(step);
  const double r = step.role == StepRole::kStatic ? 0.0 : nominal_rate_about_up_dps(plan, step);
  const double lambda = std::pow(in.placement_deg * kRadPerDeg, 2);
  const double sem = in.noise_density_dps_per_sqrt_hz / std::sqrt(step.duration_s);
  const double own = in.magnetometer_rate_rel_std ? *in.magnetometer_rate_rel_std * r : 0.0;
  // A floor far below any noise keeps Σ invertible for a noiseless prediction.
  constexpr double kSemFloorDps = 1e-12;
  const Eigen::Matrix3d cov =
      step_error_covariance({u, r, own, Eigen::Vector3d::Constant(sem)},
                            Eigen::Matrix3d::Identity(), kSemFloorDps, lambda)
          .at(lambda);
  const auto j = prediction_jacobian(CalibrationParams{}, r * u);
  return j.transpose() * cov.ldlt().solve(j);
}

// The covariance from the summed information, with the shared rpm scale error on the gains
// when the references are nominal; nothing when the information is singular.
std::optional<ParamCovariance> covariance_of(const Plan& plan, const ParamCovariance& information,
                                             const PredictionInputs& in) {
  Eigen::LDLT<ParamCovariance> ldlt(information);
  if (ldlt.info() != Eigen::Success ||
      !(ldlt.vectorD().minCoeff() > 1e-12 * ldlt.vectorD().maxCoeff()))
    return std::nullopt;
  ParamCovariance cov = ldlt.solve(ParamCovariance::Identity());
  if (!in.magnetometer_rate_rel_std) {
    const double s = plan.turntable.rpm_std_pct / 100;
    cov.block<3, 3>(0, 0).array() += s * s;
  }
  return cov;
}

double condition_of(const ParamCovariance& cov) {
  const ParamVector d = cov.diagonal().cwiseSqrt().cwiseInverse();
  const ParamCovariance corr = d.asDiagonal() * cov * d.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<ParamCovariance> eig(corr, Eigen::EigenvaluesOnly);
  const double lo = eig.eigenvalues().minCoeff(), hi = eig.eigenvalues().maxCoeff();
  return lo > 0 ? std::sqrt(hi / lo) : std::numeric_limits<double>::infinity();
}

ParamCovariance information_of(const Plan& plan, const PredictionInputs& in) {
  ParamCovariance f = ParamCovariance::Zero();
  for (const Step& s : plan.steps)
    if (fitted(plan, s)) f += step_information(plan, s, in);
  return f;
}

// Σ (std_i / tolerance_i)²: what the suggestion minimises (unit-free).
double objective(const Plan& plan, const ParamCovariance& cov) {
  double sum = 0;
  for (int k = 0; k < kParamCount; ++k)
    sum += cov(k, k) / std::pow(parameter_tolerance(plan, k), 2);
  return sum;
}

}  // namespace

double parameter_tolerance(const Plan& plan, int k) {
  switch (param_block(k)) {
    case ParamBlock::kGain:
      return plan.fit.max_gain_std;
    case ParamBlock::kAlpha:
      return plan.fit.max_alpha_std_rad;
    case ParamBlock::kBias:
      break;
  }
  return plan.fit.max_bias_std_dps;
}

std::vector<Step> candidate_steps(int placements, double duration_s) {
  std::vector<Step> out;
  const Plan seed = default_plan();
  for (const Step& s : seed.steps) {
    if (placements & static_cast<int>(Placements::kSeed)) {
      Step c = s;
      c.duration_s = duration_s;
      out.push_back(c);
    }
    if (placements & static_cast<int>(Placements::kFlipped)) {
      Step c = s;
      c.id = "flip-" + s.id;
      c.principal.sign = -c.principal.sign;
      c.duration_s = duration_s;
      out.push_back(c);
    }
  }
  if (placements & static_cast<int>(Placements::kStatic)) {
    Step c = seed.steps.front();
    c.id = "static";
    c.role = StepRole::kStatic;
    c.duration_s = duration_s;
    out.push_back(c);
  }
  return out;
}

namespace {

// Every candidate step (candidate_steps, each as long as the plan's longest step) with the
// parameters' std were it added: computed once, whichever parameters then ask.
std::vector<std::pair<Step, ParamVector>> with_each_candidate(const Plan& plan,
                                                              const PredictionInputs& in) {
  double longest = 0;
  for (const Step& s : plan.steps) longest = std::max(longest, s.duration_s);
  const ParamCovariance base = information_of(plan, in);
  std::vector<std::pair<Step, ParamVector>> out;
  for (const Step& c : candidate_steps(7, longest))
    if (const auto with = covariance_of(plan, base + step_information(plan, c, in), in))
      out.emplace_back(c, with->diagonal().cwiseSqrt());
  return out;
}

std::optional<StepSuggestion> best_of(const std::vector<std::pair<Step, ParamVector>>& candidates,
                                      int k) {
  std::optional<StepSuggestion> best;
  for (const auto& [step, std] : candidates)
    if (!best || std[k] < best->std_after) best = StepSuggestion{step, std[k]};
  return best;
}

}  // namespace

std::optional<StepSuggestion> best_added_step(const Plan& plan, const PredictionInputs& in, int k) {
  return best_of(with_each_candidate(plan, in), k);
}

Result<PlanPrediction> predict_plan(const Plan& plan, const PredictionInputs& in) {
  if (!(in.noise_density_dps_per_sqrt_hz > 0))
    return bad_input("the noise figure must be positive");
  if (!(in.placement_deg >= 0)) return bad_input("the placement error must not be negative");
  std::vector<Eigen::Vector3d> rates;
  PlanPrediction p;
  for (const Step& s : plan.steps) {
    if (!fitted(plan, s)) continue;
    rates.push_back(
        true_rate_dps(s, s.role == StepRole::kStatic ? 0.0 : nominal_rate_about_up_dps(plan, s)));
    p.total_s += s.duration_s;
  }
  const Identifiability id = check_identifiability(rates);
  if (!id.complete)
    return Error{ErrorCode::kUnidentified, "plan '" + plan.name + "': " + id.explanation};
  const auto cov = covariance_of(plan, information_of(plan, in), in);
  if (!cov)
    return Error{ErrorCode::kUnidentified, "plan '" + plan.name + "': the design is singular"};
  p.std = cov->diagonal().cwiseSqrt();
  p.condition_number = condition_of(*cov);
  std::optional<std::vector<std::pair<Step, ParamVector>>> candidates;  // once a parameter is weak
  for (int k = 0; k < kParamCount; ++k) {
    if (p.std[k] <= parameter_tolerance(plan, k)) continue;
    p.weak.push_back(k);
    if (!candidates) candidates = with_each_candidate(plan, in);
    auto best = best_of(*candidates, k);
    std::string limit;
    if (best && best->std_after > 0.9 * p.std[k]) {
      best.reset();
      const double s = plan.turntable.rpm_std_pct / 100;
      limit = param_block(k) == ParamBlock::kGain && !in.magnetometer_rate_rel_std &&
                      s >= 0.5 * p.std[k]
                  ? strf(
                        "the turntable's rpm uncertainty (±%g %%, turntable.rpm_std_pct), "
                        "shared by every step: measure each step's rate (a magnetometer), or "
                        "lower rpm_std_pct with a calibrated tachometer",
                        plan.turntable.rpm_std_pct)
                  : "no single step lowers it by a tenth: lengthen the steps or repeat them";
    }
    p.fixes.push_back(best);
    p.limits.push_back(limit);
  }
  return p;
}

Result<PlanSuggestion> suggest_plan(const Plan& base, const PredictionInputs& in, double budget_s,
                                    int placements, double step_s, double setup_s) {
  if (!(step_s > 0) || !(setup_s >= 0)) return bad_input("step and setup times must be positive");
  const double steps = std::floor(budget_s / (step_s + setup_s));
  if (!(steps <= kMaxSuggestedSteps))
    return bad_input(
        strf("the budget holds %.3g steps of %g s (%g s to place each), more than a "
             "bench session's %d: shorten the budget or lengthen the steps",
             steps, step_s, setup_s, kMaxSuggestedSteps));
  const int n = static_cast<int>(steps);
  const std::vector<Step> candidates = candidate_steps(placements, step_s);
  if (candidates.empty()) return bad_input("no placements to choose from");
  Plan plan = base;
  plan.name = strf("suggested (%.0f min)", budget_s / 60);
  plan.steps.clear();
  // Greedy: the information so far plus a ridge far below any step's, so that the first steps
  // (before the design identifies everything) are compared on what they add.
  ParamCovariance info = ParamCovariance::Zero();
  std::vector<ParamCovariance> adds;
  for (const Step& c : candidates) adds.push_back(step_information(plan, c, in));
  const double ridge = 1e-9 * adds.front().trace();
  std::map<std::string, int> used;
  for (int i = 0; i < n; ++i) {
    double best_value = std::numeric_limits<double>::infinity();
    size_t best = 0;
    for (size_t c = 0; c < candidates.size(); ++c) {
      const ParamCovariance trial = info + adds[c] + ridge * ParamCovariance::Identity();
      const double value = objective(plan, trial.ldlt().solve(ParamCovariance::Identity()));
      if (value < best_value) {
        best_value = value;
        best = c;
      }
    }
    info += adds[best];
    Step s = candidates[best];
    const int repeat = ++used[s.id];
    if (repeat > 1) s.id += strf("-%d", repeat);
    plan.steps.push_back(s);
  }
  auto prediction = predict_plan(plan, in);
  if (!prediction)
    return Error{prediction.error().code,
                 strf("a budget of %.0f min holds %d steps of %.0f s (with %.0f s to place each): "
                      "too few to determine every parameter; ",
                      budget_s / 60, n, step_s, setup_s) +
                     prediction.error().message};
  // The seed's nine steps, each lengthened so that the plan takes the same time.
  Plan seed = default_plan();
  seed.turntable = base.turntable;
  seed.fit = base.fit;
  const double each = budget_s / static_cast<double>(seed.steps.size()) - setup_s;
  if (!(each > 0))
    return bad_input(
        strf("a budget of %.0f min is too short for the seed's nine steps", budget_s / 60));
  for (Step& s : seed.steps) s.duration_s = each;
  auto default_prediction = predict_plan(seed, in);
  if (!default_prediction) return default_prediction.error();
  return PlanSuggestion{plan, *prediction, *default_prediction};
}

}  // namespace gyrocal
