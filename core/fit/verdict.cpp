#include "core/fit/verdict.hpp"

#include <cmath>

#include "core/base/text.hpp"

namespace gyrocal {

namespace {

// A group's standard errors against its tolerance, and the step that would fix the worst.
GroupPrecision group_precision(ParamBlock block, const FitReport& report,
                               const FitOptions& options) {
  const ParamVector& std_error = report.std_error;
  GroupPrecision p;
  p.group = block;
  p.tolerance = options.verdict.tolerance(block);
  p.worst = worst_in_block(std_error, block);
  for (int k = block_first(block); k < block_first(block) + block_size(block); ++k)
    if (!(std_error[k] <= p.tolerance)) p.beyond.push_back(k);
  p.worst_std = std_error[p.worst];
  p.ok = p.beyond.empty();
  p.accepted_weak = !p.ok && options.verdict.accepts_weak(block);
  if (!p.ok && options.precision_fix) p.fix = options.precision_fix(p.worst, report);
  return p;
}

// "biases beyond their tolerance: bias bx ±0.26 °/s, bias by ±0.25 °/s > 0.02 °/s
// (fit.max_bias_std_dps); add …".
std::string precision_text(const GroupPrecision& p, const ParamVector& std_error) {
  std::string list;
  for (const int k : p.beyond)
    list += strf("%s%s ±%s", list.empty() ? "" : ", ",
                 std::string(kParamNames.at(static_cast<size_t>(k))).c_str(),
                 param_figure(k, std_error[k]).c_str());
  std::string text =
      strf("%s beyond their tolerance: %s > %s (fit.%s)", plural_name(p.group), list.c_str(),
           param_figure(p.worst, p.tolerance).c_str(), ParamTolerances::key(p.group));
  if (!p.fix.empty()) text += "; " + p.fix;
  return text;
}

// An angle or a bias whose std exceeds its own magnitude, though within tolerance: consistent
// with zero, still worth applying (its value is the best estimate).
void add_consistent_with_zero(const FitReport& report, Verdict& v) {
  const ParamVector value = report.params.to_vector();
  for (int k = block_first(ParamBlock::kAlpha); k < kParamCount; ++k)
    if (report.std_error[k] > std::abs(value[k]) &&
        report.std_error[k] <= v.precision.at(static_cast<size_t>(param_block(k))).tolerance)
      v.warnings.push_back(strf("%s is %+.2g ± %s: consistent with zero, applied as fitted",
                                std::string(kParamNames.at(static_cast<size_t>(k))).c_str(),
                                value[k], param_figure(k, report.std_error[k]).c_str()));
}

}  // namespace

Verdict decide_verdict(const FitReport& report, const std::vector<SuspectStep>& loo_suspects,
                       const std::vector<std::string>& chi2_suspects, size_t fitted,
                       const FitOptions& options) {
  std::vector<std::string> condemn, unchecked;
  if (report.termination == FitTermination::kMaxEvaluations)
    condemn.push_back(
        strf("NLopt stopped at its evaluation limit (%d) before converging", report.evaluations));
  for (const std::string& id : options.failed_steps)
    condemn.push_back("step " + id + " failed its live checks and was left out of the fit");
  if (report.p_value && *report.p_value < options.verdict.p_value_min)
    condemn.push_back(
        strf("chi2 %.2f on %d dof, p-value %.3g below p_value_min %.3g: the "
             "residuals are larger than the noise explains",
             report.chi2, report.dof, *report.p_value, options.verdict.p_value_min));
  for (const SuspectStep& s : loo_suspects)
    condemn.push_back(
        strf("step %s: its leave-one-out residual is %.1f standard errors "
             "(suspect_sigma %.3g)",
             s.step_id.c_str(), s.z, options.verdict.suspect_sigma));
  for (const std::string& id : chi2_suspects)
    condemn.push_back("step " + id + " carries more than half of a failing chi2");
  for (const StepResidual& s : report.steps)
    if (s.pose_error_deg && *s.pose_error_deg > options.verdict.max_pose_error_deg)
      condemn.push_back(strf(
          "step %s: the platter's axis was %.2f° ± %.2f° from the step's up axis (the calibrated "
          "spin axis, the step left out; fit.max_pose_error_deg %.3g): a crooked cube or a wrong "
          "wedge — place it as the step says and redo it",
          s.step_id.c_str(), *s.pose_error_deg, s.pose_error_std_deg.value_or(0),
          options.verdict.max_pose_error_deg));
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
      v.warnings.push_back(precision_text(p, report.std_error) +
                           strf("; accepted weak by the plan (fit.accept_weak): its exports "
                                "mark the %s weak",
                                plural_name(p.group)));
    else
      imprecise.push_back(
          precision_text(p, report.std_error) +
          strf("; or accept them weak: fit.accept_weak = [\"%s\"]", to_string(p.group)));
  }
  v.precise = imprecise.empty();
  v.status = !condemn.empty() || !imprecise.empty() ? VerdictStatus::kNotTrustworthy
             : !unchecked.empty()                   ? VerdictStatus::kNotChecked
                                                    : VerdictStatus::kTrustworthy;
  v.accepted = v.status == VerdictStatus::kTrustworthy ||
               (v.status == VerdictStatus::kNotChecked && options.verdict.accept_unchecked);
  v.reasons = condemn;
  v.reasons.insert(v.reasons.end(), imprecise.begin(), imprecise.end());
  v.reasons.insert(v.reasons.end(), unchecked.begin(), unchecked.end());
  add_consistent_with_zero(report, v);
  if (report.p_value && *report.p_value > options.verdict.p_value_max)
    v.warnings.push_back(
        strf("p-value %.3g above p_value_max %.3g: the residuals are smaller "
             "than the stated noise explains (the capture noise is over-stated)",
             *report.p_value, options.verdict.p_value_max));
  if (!report.placement.estimated && !report.placement.note.empty())
    v.warnings.push_back(strf("placement error: the plan's %.3g deg was used, not estimated: %s",
                              report.placement.prior_deg, report.placement.note.c_str()));
  return v;
}

}  // namespace gyrocal
