#include "core/design/plan_advisor.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <limits>
#include <map>

#include "core/base/text.hpp"
#include "core/base/units.hpp"
#include "core/design/sequential_information.hpp"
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

// One step's part of the fit at the nominal sensor (M = I): its Jacobian J and its mean's
// covariance Σ, the fit's error model (core/fit/error_model.hpp) at the assumed noise,
// reference error and placement.
StepTerms step_terms(const Plan& plan, const Step& step, const PredictionInputs& in) {
  const Eigen::Vector3d u = up_axis(step);
  const double r = step.role == StepRole::kStatic ? 0.0 : nominal_rate_about_up_dps(plan, step);
  const double lambda = std::pow(in.placement_deg * kRadPerDeg, 2);
  const double sem = in.noise_density_dps_per_sqrt_hz / std::sqrt(step.duration_s);
  const double own = in.magnetometer_rate_rel_std ? *in.magnetometer_rate_rel_std * r : 0.0;
  // A floor far below any noise keeps Σ invertible for a noiseless prediction.
  constexpr double kSemFloorDps = 1e-12;
  // The rate along u as the fit has it: shortened by the tilt, to r·(1 − σ_p²) on average.
  return {prediction_jacobian(CalibrationParams{}, r * (1 - lambda) * u),
          step_error_covariance({u, r, own, Eigen::Vector3d::Constant(sem)},
                                Eigen::Matrix3d::Identity(), kSemFloorDps, lambda)
              .at(lambda)};
}

// The information one step adds, Jᵀ Σ⁻¹ J, when the steps' errors are independent.
ParamCovariance step_information(const Plan& plan, const Step& step, const PredictionInputs& in) {
  const StepTerms t = step_terms(plan, step, in);
  return t.jacobian.transpose() * t.cov.ldlt().solve(t.jacobian);
}

// The shared rpm scale error on the gains when the references are nominal (one turntable for
// every step): what no added step lowers.
void add_shared_rpm_error(const Plan& plan, const PredictionInputs& in, ParamCovariance& cov) {
  if (in.magnetometer_rate_rel_std) return;
  const double s = plan.turntable.rpm_std_pct / 100;
  cov.block<3, 3>(0, 0).array() += s * s;
}

// The covariance from the summed information, with the shared rpm scale error; nothing when
// the information is singular.
std::optional<ParamCovariance> covariance_of(const Plan& plan, const ParamCovariance& information,
                                             const PredictionInputs& in) {
  Eigen::LDLT<ParamCovariance> ldlt(information);
  if (ldlt.info() != Eigen::Success ||
      !(ldlt.vectorD().minCoeff() > 1e-12 * ldlt.vectorD().maxCoeff()))
    return std::nullopt;
  ParamCovariance cov = ldlt.solve(ParamCovariance::Identity());
  add_shared_rpm_error(plan, in, cov);
  return cov;
}

double condition_of(const ParamCovariance& cov) {
  const ParamVector d = cov.diagonal().cwiseSqrt().cwiseInverse();
  const ParamCovariance corr = d.asDiagonal() * cov * d.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<ParamCovariance> eig(corr, Eigen::EigenvaluesOnly);
  const double lo = eig.eigenvalues().minCoeff(), hi = eig.eigenvalues().maxCoeff();
  return lo > 0 ? std::sqrt(hi / lo) : std::numeric_limits<double>::infinity();
}

// A plan's steps as the fit will have them, taken in the plan's order, each after the one
// before and the time to place the cube: with the bias's random walk they share K²·D
// (core/fit/bias_drift.hpp), so that their information does not add step by step.
// A rotating step's static window, as the fit reads it (fit.use_static_windows): the platter
// stopped for turntable.static_window_s with the cube placed, a zero-rate reading of the bias
// at that placement seconds before it turns.
bool has_window(const Plan& plan, const Step& s) {
  return s.role == StepRole::kCalibrate && plan.fit.use_static && plan.fit.use_static_windows &&
         plan.turntable.static_window_s > 0;
}

struct PlanDesign {
  SequentialInformation information;
  double next_start_s = 0;  // when a step appended to the plan would start

  PlanDesign(const Plan& plan, const PredictionInputs& in)
      : information(plan.fit.bias_rw_dps_per_sqrt_s) {
    for (const Step& s : plan.steps) add(plan, s, in);
  }
  ParamCovariance with(const Plan& plan, const Step& s, const PredictionInputs& in) const {
    if (!fitted(plan, s)) return information.information();
    if (!has_window(plan, s)) return information.with(step_terms(plan, s, in), turning(plan, s));
    SequentialInformation more = information;
    more.append(step_terms(plan, window_of(plan, s), in), window_span(plan));
    return more.with(step_terms(plan, s, in), turning(plan, s));
  }
  void add(const Plan& plan, const Step& s, const PredictionInputs& in) {
    if (fitted(plan, s)) {
      if (has_window(plan, s))
        information.append(step_terms(plan, window_of(plan, s), in), window_span(plan));
      information.append(step_terms(plan, s, in), turning(plan, s));
    }
    next_start_s += window_s(plan, s) + s.duration_s + in.setup_s;
  }

 private:
  static double window_s(const Plan& plan, const Step& s) {
    return s.role == StepRole::kStatic ? 0.0 : plan.turntable.static_window_s;
  }
  static Step window_of(const Plan& plan, const Step& s) {
    Step w = s;
    w.role = StepRole::kStatic;
    w.duration_s = plan.turntable.static_window_s;
    return w;
  }
  StepSpan window_span(const Plan& plan) const {
    return {next_start_s, plan.turntable.static_window_s};
  }
  StepSpan turning(const Plan& plan, const Step& s) const {
    return {next_start_s + window_s(plan, s), s.duration_s};
  }
};

// How far a design is from the plan's tolerances: first the parameters' excess over them,
// Σ max(0, std/tol − 1)², zero once every parameter is within; then Σ (std/tol)², which orders
// designs that all reach them. Unit-free; compared lexicographically.
struct Shortfall {
  double excess = 0, sum = 0;
  bool operator<(const Shortfall& o) const {
    return excess != o.excess ? excess < o.excess : sum < o.sum;
  }
};

Shortfall shortfall_of(const Plan& plan, const ParamCovariance& cov) {
  Shortfall f;
  for (int k = 0; k < kParamCount; ++k) {
    const double ratio = std::sqrt(std::max(0.0, cov(k, k))) / parameter_tolerance(plan, k);
    f.excess += std::pow(std::max(0.0, ratio - 1), 2);
    f.sum += ratio * ratio;
  }
  return f;
}

// The covariance of a design's information for judging it: a ridge far below any step's keeps
// a design that does not yet determine everything comparable, and the shared rpm uncertainty
// limits the gains as it does in the prediction.
ParamCovariance judged_covariance(const Plan& plan, const ParamCovariance& information,
                                  const PredictionInputs& in, double ridge) {
  ParamCovariance cov =
      (information + ridge * ParamCovariance::Identity()).ldlt().solve(ParamCovariance::Identity());
  add_shared_rpm_error(plan, in, cov);
  return cov;
}

// Greedy design: to `plan`, the candidate that most lowers the shortfall is appended, one at a
// time, until every parameter is within its tolerance, no candidate lowers the excess by a
// hundredth (what is left is limited by something no step changes), or `max_added` steps. Each
// candidate is judged as the fit will have it, after the steps before it and sharing their
// bias walk. Returns the chosen candidates' indexes, in order.
std::vector<size_t> add_steps_greedily(const Plan& plan, const std::vector<Step>& candidates,
                                       const PredictionInputs& in, int max_added) {
  double scale = 0;
  for (const Step& c : candidates) scale = std::max(scale, step_information(plan, c, in).trace());
  const double ridge = 1e-9 * scale;
  PlanDesign design(plan, in);
  std::vector<size_t> chosen;
  Shortfall now =
      shortfall_of(plan, judged_covariance(plan, design.information.information(), in, ridge));
  while (static_cast<int>(chosen.size()) < max_added && now.excess > 0) {
    Shortfall best_value{std::numeric_limits<double>::infinity(), 0};
    size_t best = 0;
    for (size_t c = 0; c < candidates.size(); ++c) {
      const Shortfall value = shortfall_of(
          plan, judged_covariance(plan, design.with(plan, candidates[c], in), in, ridge));
      if (value < best_value) {
        best_value = value;
        best = c;
      }
    }
    if (!(best_value.excess < 0.99 * now.excess)) break;
    design.add(plan, candidates[best], in);
    chosen.push_back(best);
    now = best_value;
  }
  return chosen;
}

// The placements whose steps the plan's fit would use: static ones only where it fits them.
int usable(const Plan& plan, int placements) {
  return plan.fit.use_static ? placements : placements & ~static_cast<int>(Placements::kStatic);
}

// The candidates' steps appended to a plan, a repeated one with "-2", "-3" after its id.
void append_steps(const std::vector<Step>& candidates, const std::vector<size_t>& chosen,
                  Plan& plan) {
  for (const size_t c : chosen) {
    Step s = candidates[c];
    const std::string base = s.id;
    for (int repeat = 2; plan.find_step(s.id); ++repeat) s.id = strf("%s-%d", base.c_str(), repeat);
    plan.steps.push_back(s);
  }
}

}  // namespace

double parameter_tolerance(const Plan& plan, int k) {
  return plan.fit.tolerance(param_block(k));
}

std::vector<Step> candidate_steps(int placements, double duration_s) {
  std::vector<Step> out;
  const Plan seed = seed_plan();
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
  const PlanDesign design(plan, in);
  std::vector<std::pair<Step, ParamVector>> out;
  for (const Step& c : candidate_steps(usable(plan, kAllPlacements), longest))
    if (const auto with = covariance_of(plan, design.with(plan, c, in), in))
      out.emplace_back(c, with->diagonal().cwiseSqrt());
  return out;
}

std::optional<StepSuggestion> best_of(const std::vector<std::pair<Step, ParamVector>>& candidates,
                                      int k) {
  std::optional<StepSuggestion> best;
  for (const auto& [step, predicted] : candidates)
    if (!best || predicted[k] < best->std_after) best = StepSuggestion{step, predicted[k]};
  return best;
}

}  // namespace

std::string what_limits(const Plan& plan, const PredictionInputs& in, int k, double std_error) {
  const double s = plan.turntable.rpm_std_pct / 100;
  if (param_block(k) == ParamBlock::kGain && !in.magnetometer_rate_rel_std && s >= 0.5 * std_error)
    return strf(
        "the turntable's rpm uncertainty (±%g %%, turntable.rpm_std_pct), shared by every step: "
        "measure each step's rate (a magnetometer), or lower rpm_std_pct with a calibrated "
        "tachometer",
        plan.turntable.rpm_std_pct);
  return "no single step lowers it by a tenth: lengthen the steps or repeat them";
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
  const auto cov = covariance_of(plan, PlanDesign(plan, in).information.information(), in);
  if (!cov)
    return Error{ErrorCode::kUnidentified, "plan '" + plan.name + "': the design is singular"};
  p.std_error = cov->diagonal().cwiseSqrt();
  p.condition_number = condition_of(*cov);
  std::optional<std::vector<std::pair<Step, ParamVector>>> candidates;  // once a parameter is weak
  for (int k = 0; k < kParamCount; ++k) {
    if (p.std_error[k] <= parameter_tolerance(plan, k)) continue;
    p.weak.push_back(k);
    if (!candidates) candidates = with_each_candidate(plan, in);
    auto best = best_of(*candidates, k);
    std::string limit;
    if (best && best->std_after > 0.9 * p.std_error[k]) {
      best.reset();
      limit = what_limits(plan, in, k, p.std_error[k]);
    }
    p.fixes.push_back(best);
    p.limits.push_back(limit);
  }
  return p;
}

Result<PlanCompletion> complete_plan(const Plan& plan, const PredictionInputs& inputs,
                                     int placements, double step_s, double setup_s, int max_added) {
  PredictionInputs in = inputs;
  in.setup_s = setup_s;
  auto before = predict_plan(plan, in);
  if (!before) return before.error();
  if (!(step_s > 0) || !(setup_s >= 0)) return bad_input("step and setup times must be positive");
  std::vector<Step> candidates = candidate_steps(usable(plan, placements), step_s);
  if (candidates.empty()) return bad_input("no placements to choose from");
  PlanCompletion out;
  out.plan = plan;
  append_steps(candidates, add_steps_greedily(plan, candidates, in, max_added), out.plan);
  out.added.assign(out.plan.steps.begin() + static_cast<std::ptrdiff_t>(plan.steps.size()),
                   out.plan.steps.end());
  for (const Step& s : out.added) out.added_s += s.duration_s + setup_s;
  auto after = predict_plan(out.plan, in);
  if (!after) return after.error();
  out.prediction = *after;
  out.before = *before;
  return out;
}

Result<PlanSuggestion> suggest_plan(const Plan& base, const PredictionInputs& inputs,
                                    double budget_s, int placements, double step_s,
                                    double setup_s) {
  if (!(step_s > 0) || !(setup_s >= 0)) return bad_input("step and setup times must be positive");
  PredictionInputs in = inputs;
  in.setup_s = setup_s;
  const double steps = std::floor(budget_s / (step_s + setup_s));
  if (!(steps <= kMaxSuggestedSteps))
    return bad_input(
        strf("the budget holds %.3g steps of %g s (%g s to place each), more than a "
             "bench session's %d: shorten the budget or lengthen the steps",
             steps, step_s, setup_s, kMaxSuggestedSteps));
  const int n = static_cast<int>(steps);
  const std::vector<Step> candidates = candidate_steps(usable(base, placements), step_s);
  if (candidates.empty()) return bad_input("no placements to choose from");
  Plan plan = base;
  plan.name = strf("suggested (%.0f min)", budget_s / 60);
  plan.steps.clear();
  append_steps(candidates, add_steps_greedily(plan, candidates, in, n), plan);
  auto prediction = predict_plan(plan, in);
  if (!prediction)
    return Error{prediction.error().code,
                 strf("a budget of %.0f min holds %d steps of %.0f s (with %.0f s to place each): "
                      "too few to determine every parameter; ",
                      budget_s / 60, n, step_s, setup_s) +
                     prediction.error().message};
  // The seed's nine steps, each lengthened so that the plan takes the same time.
  Plan seed = seed_plan();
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
