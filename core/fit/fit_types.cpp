#include "core/fit/fit_types.hpp"

#include <sstream>

namespace gyrocal {

const char* to_string(FitMethod method) {
  return method == FitMethod::kLinear ? "linear" : "nlopt";
}
const char* to_string(FitLoss loss) {
  return loss == FitLoss::kL2 ? "l2" : "huber";
}

Status validate_fit_options(const FitOptions& o) {
  auto fail = [](const char* m) { return Status(bad_input(std::string("fit options: ") + m)); };
  if (o.loss == FitLoss::kHuber && o.method != FitMethod::kNlopt)
    return fail("the Huber loss needs the nlopt method");
  if (!(o.huber_delta > 0)) return fail("huber_delta must be > 0");
  if (!(o.placement_std_deg >= 0)) return fail("placement_std_deg must be >= 0");
  if (!(o.bias_rw_dps_per_sqrt_s >= 0)) return fail("bias_rw_dps_per_sqrt_s must be >= 0");
  if (!(o.shared_rate_rel_std >= 0)) return fail("shared_rate_rel_std must be >= 0");
  if (!(o.sem_floor_dps > 0)) return fail("sem_floor_dps must be > 0");
  if (!(o.verdict.suspect_sigma > 0)) return fail("suspect_sigma must be > 0");
  if (o.max_evaluations < 1) return fail("max_evaluations must be >= 1");
  if (o.min_placement_dof < 1) return fail("min_placement_dof must be >= 1");
  if (o.p_value_draws < 50) return fail("p_value_draws must be >= 50");
  if (!(o.verdict.p_value_min >= 0 && o.verdict.p_value_min < o.verdict.p_value_max &&
        o.verdict.p_value_max <= 1))
    return fail("p_value_min and p_value_max must satisfy 0 <= min < max <= 1");
  return ok_status();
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

}  // namespace gyrocal
