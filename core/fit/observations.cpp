#include "core/fit/observations.hpp"

#include <algorithm>
#include <cmath>

#include "core/base/temperature_span.hpp"
#include "core/model/geometry.hpp"

namespace gyrocal {

ReferenceRate choose_reference_rate(const Plan& plan, const Step& step,
                                    const std::optional<MagnetometerRate>& magnetometer,
                                    std::optional<double> operator_rpm) {
  ReferenceRate r;
  if (step.role == StepRole::kStatic) return r;  // the platter is stopped: exactly zero
  const double sign = direction_sign(plan.turntable.direction);
  if (magnetometer) {
    r.rate_about_up_dps = magnetometer->rate_about_up_dps;
    r.std_dps = magnetometer->std_dps;
    r.source = RateSource::kMagnetometer;
    return r;
  }
  const double rel = plan.turntable.rpm_std_pct / 100;
  if (step.rpm || operator_rpm) {
    const double rpm = step.rpm ? *step.rpm : *operator_rpm;
    r.rate_about_up_dps = sign * rpm * kDpsPerRpm;
    r.source = RateSource::kOperator;
  } else {
    r.rate_about_up_dps = nominal_rate_about_up_dps(plan, step);
    r.source = RateSource::kNominal;
  }
  r.std_dps = std::abs(r.rate_about_up_dps) * rel;
  return r;
}

FitObservation make_observation(const Step& step, const CaptureSummary& capture,
                                const ReferenceRate& reference) {
  FitObservation o;
  o.step_id = step.id;
  o.role = step.role;
  o.up = up_axis(step);
  o.rate_about_up_dps = reference.rate_about_up_dps;
  // Shared errors go to the fit as one scale term; only a per-step measurement is the step's own.
  o.rate_std_dps = reference.source == RateSource::kMagnetometer ? reference.std_dps : 0.0;
  o.mean_dps = capture.mean_dps;
  o.sem_dps = capture.sem_dps;
  o.temp_c = capture.temp_mean_c;
  o.start_s = capture.clock_start_s;
  o.duration_s = capture.averaged_s();
  return o;
}

std::optional<FitObservation> window_observation(const Step& step, const StaticWindow& window) {
  if (step.role == StepRole::kStatic || !(window.gyro_sem_dps.minCoeff() > 0) ||
      window.n < StaticWindowCollector::kMinSamples)
    return std::nullopt;
  FitObservation o;
  o.step_id = step.id;
  o.role = StepRole::kStatic;
  o.static_window = true;
  o.up = up_axis(step);
  o.mean_dps = window.gyro_mean_dps;
  o.sem_dps = window.gyro_sem_dps;
  o.temp_c = window.temp_c;
  o.start_s = window.clock_start_s;
  o.duration_s = window.duration_s;
  return o;
}

std::vector<FitObservation> make_observations(const std::vector<CapturedStep>& steps,
                                              bool use_static, bool use_windows) {
  std::vector<FitObservation> out;
  for (const auto& s : steps) {
    if (use_static && use_windows && s.step->role == StepRole::kCalibrate && s.still)
      if (auto window = window_observation(*s.step, *s.still)) out.push_back(*window);
    if (use_static || s.step->role != StepRole::kStatic)
      out.push_back(make_observation(*s.step, s.capture, s.reference));
  }
  return out;
}

FitOptions fit_options_for(const Plan& plan, const std::vector<CapturedStep>& steps) {
  FitOptions o;
  o.placement_std_deg = plan.turntable.placement_std_deg;
  o.verdict = plan.fit;  // the thresholds alone: what goes into the fit is set here
  o.bias_rw_dps_per_sqrt_s = plan.fit.bias_rw_dps_per_sqrt_s;
  o.estimate_bias_rw = plan.fit.estimate_bias_rw;
  for (const auto& s : steps)
    if (s.step->role == StepRole::kCalibrate && s.reference.source != RateSource::kMagnetometer &&
        s.reference.rate_about_up_dps != 0)
      o.shared_rate_rel_std = plan.turntable.rpm_std_pct / 100;
  // The bias against temperature, when every fitted step has one and they span enough.
  TemperatureSpan span;
  bool all = true;
  for (const auto& s : steps) {
    if (s.step->role == StepRole::kValidate) continue;
    if (s.step->role == StepRole::kStatic && !plan.fit.use_static) continue;  // not fitted
    if (!s.capture.temp_mean_c) {
      all = false;
      break;
    }
    span.add(*s.capture.temp_mean_c);
  }
  if (all && span.count > 0 && span.span_c() >= plan.fit.temp_range_c)
    o.temperature_reference_c = span.mean_c();
  return o;
}

}  // namespace gyrocal
