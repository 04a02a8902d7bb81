#include "core/checks/step_monitor.hpp"

#include <cmath>

#include "core/base/text.hpp"
#include "core/model/geometry.hpp"

namespace gyrocal {

CheckStatus StepChecks::overall() const {
  return worst(worst(rpm.status, oscillation.status), worst(resolution.status, pose.status));
}

std::vector<std::string> StepChecks::problems() const {
  std::vector<std::string> out;
  const std::pair<const char*, const CheckResult*> all[] = {
      {"rpm", &rpm}, {"oscillation", &oscillation}, {"resolution", &resolution}, {"pose", &pose}};
  for (const auto& [name, r] : all)
    if (r->status == CheckStatus::kWarn || r->status == CheckStatus::kFail)
      out.push_back(std::string(name) + " " + to_string(r->status) + ": " + r->reason);
  return out;
}

StepMonitor::StepMonitor(const Plan& plan, const Step& step, double rate_hz)
    : plan_(&plan),
      step_(&step),
      rate_hz_(rate_hz),
      settler_(plan.checks, step.role != StepRole::kStatic, nominal_rate_about_up_dps(plan, step)),
      rpm_(plan.checks, step.role != StepRole::kStatic, nominal_rate_about_up_dps(plan, step)) {
  if (rate_hz_ > 0 && rate_hz_ <= WelchSpectrum::kMaxRateHz)
    spectrum_ = std::make_unique<WelchSpectrum>(rate_hz_, step.duration_s);
}

void StepMonitor::count(const Sample& s) {
  rpm_.add(s);
  if (spectrum_) {
    spectrum_->add(s.gyro_dps);
    return;
  }
  // Without a declared rate, the first 64 samples' time stamps set it.
  early_.push_back(s);
  if (early_.size() == 64) {
    const double span = early_.back().t_s - early_.front().t_s;
    if (span > 0 && 63 / span <= WelchSpectrum::kMaxRateHz) {
      rate_hz_ = 63 / span;
      spectrum_ = std::make_unique<WelchSpectrum>(rate_hz_, step_->duration_s);
      for (const Sample& e : early_) spectrum_->add(e.gyro_dps);
    }
    early_.clear();
  }
}

bool StepMonitor::add(const Sample& s, std::vector<Sample>& released) {
  resolution_.add(s.gyro_dps);
  if (settler_.settled()) {  // the common case: no copy
    count(s);
    return true;
  }
  const size_t before = released.size();
  settler_.add(s, released);
  for (size_t i = before; i < released.size(); ++i) count(released[i]);
  return false;
}

void StepMonitor::finish(std::vector<Sample>& counted) {
  const size_t before = counted.size();
  settler_.finish(counted);
  for (size_t i = before; i < counted.size(); ++i) count(counted[i]);
}

std::string StepMonitor::waiting_reason() const {
  if (settler_.settled()) return {};
  const double limit = plan_->checks.settle_pct;
  if (!settler_.turning()) return "the platter is stopped: start it";
  if (const auto change = settler_.last_change_pct())
    return strf("waiting for the platter to settle: %.2f %% > %.2f %% between seconds", *change,
                limit);
  return strf(
      "waiting for the platter to settle: comparing the first seconds' rates (within "
      "%.2f %%)",
      limit);
}

StepChecks StepMonitor::checks(const CaptureSummary& capture, const ReferenceRate& reference,
                               const std::optional<Eigen::Vector3d>& still_accel_g) const {
  StepChecks c;
  const double nominal_rpm = step_->rpm.value_or(plan_->turntable.rpm);
  c.rpm = rpm_.result(settler_, reference, step_->role == StepRole::kStatic ? 0 : nominal_rpm);
  c.settled_after_s = settler_.discarded_s();
  const double rotation_hz = std::abs(capture.mean_dps.norm()) / 360.0;
  if (spectrum_) c.lines = spectrum_->lines(step_->role == StepRole::kStatic ? 0 : rotation_hz);
  c.oscillation = oscillation_check(c.lines, plan_->checks, spectrum_ ? spectrum_->segments() : 0);
  c.step_dps = resolution_.step_dps();
  c.resolution = resolution_.result(plan_->checks, capture.std_dps, capture.sem_dps);
  c.pose = pose_check(*plan_, *step_, still_accel_g ? still_accel_g : capture.accel_mean_g,
                      capture.mean_dps, !still_accel_g.has_value());
  return c;
}

}  // namespace gyrocal
