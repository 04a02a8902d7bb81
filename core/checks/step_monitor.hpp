// The live checks of one step, fed sample by sample while it is captured (bounded memory,
// O(1) amortised per sample) and read at any time: the same object serves `run`, replay and
// the wizard's display. docs/checks.md describes each check and its thresholds.
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "core/base/check.hpp"
#include "core/checks/capture_stats.hpp"
#include "core/checks/pose_check.hpp"
#include "core/checks/reference_rate.hpp"
#include "core/checks/resolution_check.hpp"
#include "core/checks/rpm_check.hpp"
#include "core/dsp/spectrum.hpp"
#include "core/model/plan.hpp"

namespace gyrocal {

struct StepChecks {
  CheckResult rpm, oscillation, resolution, pose;
  std::vector<SpectralLine> lines;
  Eigen::Vector3d step_dps = Eigen::Vector3d::Zero();
  double settled_after_s = 0;  // samples before this were not counted

  CheckStatus overall() const;
  // The reasons of the checks that warn or fail, one per line, prefixed by the check's name.
  std::vector<std::string> problems() const;
};

class StepMonitor {
 public:
  // `rate_hz` 0: estimated from the first samples.
  StepMonitor(const Plan& plan, const Step& step, double rate_hz);

  // True when `s` itself counts toward the step's statistics now (the rate has settled);
  // otherwise the samples that now count, if any, are appended to `released`.
  bool add(const Sample& s, std::vector<Sample>& released);
  // At the end of the capture, releases whatever is still held back.
  void finish(std::vector<Sample>& counted);
  // `still_accel_g`: the accelerometer's mean over the step's static window, when it has one:
  // the pose check's gravity then, for on a turning platter the accelerometer also feels the
  // pull toward the axis (0.06 g at 5 cm: 3.5° of apparent tilt).
  StepChecks checks(const CaptureSummary& capture, const ReferenceRate& reference,
                    const std::optional<Eigen::Vector3d>& still_accel_g = std::nullopt) const;
  // Whether samples count now (the platter has settled, or settling was given up on).
  bool settled() const { return settler_.settled(); }
  // While not settled, what it waits for, in the operator's words.
  std::string waiting_reason() const;
  // The spectrum of the counted samples so far (null before the rate is known).
  const WelchSpectrum* spectrum() const { return spectrum_.get(); }

 private:
  void count(const Sample& s);

  const Plan* plan_;
  const Step* step_;
  double rate_hz_;
  Settler settler_;
  RpmCheck rpm_;
  ResolutionCheck resolution_;
  std::unique_ptr<WelchSpectrum> spectrum_;
  std::vector<Sample> early_;  // counted samples seen before the rate is known
};

}  // namespace gyrocal
