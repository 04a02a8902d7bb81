#include "core/resolution_check.hpp"

#include <cmath>

#include "core/text.hpp"

namespace gyrocal {

namespace {
// Differences below this are equal readings written with six decimals.
constexpr double kSame = 2e-6;
}  // namespace

void ResolutionCheck::add(const Eigen::Vector3d& g) {
  for (int a = 0; a < 3; ++a) {
    if (n_ > 0) {
      const double d = std::abs(g[a] - last_[a]);
      if (d > kSame && (min_step_[a] == 0 || d < min_step_[a])) min_step_[a] = d;
    }
    if (first_[a].size() < kKept) first_[a].push_back(g[a]);
  }
  last_ = g;
  ++n_;
}

Eigen::Vector3d ResolutionCheck::step_dps() const {
  Eigen::Vector3d out = Eigen::Vector3d::Zero();
  for (int a = 0; a < 3; ++a) {
    const double q = min_step_[a];
    if (q <= 1e-5 || first_[a].size() < 16)
      continue;  // finer than the file's six decimals: continuous
    int on = 0, total = 0;
    for (size_t i = 1; i < first_[a].size(); ++i) {
      const double k = (first_[a][i] - first_[a][i - 1]) / q;
      on += std::abs(k - std::round(k)) < 0.02 + kSame / q;
      ++total;
    }
    if (on >= 0.98 * total) out[a] = q;
  }
  return out;
}

CheckResult ResolutionCheck::result(const CheckThresholds& t) const {
  CheckResult r;
  r.threshold = t.resolution_fail_factor * t.lsb_dps;
  if (n_ < 16) {
    r.reason = "too few readings to tell the resolution";
    return r;
  }
  const Eigen::Vector3d step = step_dps();
  r.value = step.maxCoeff();
  std::string coarse;
  for (int a = 0; a < 3; ++a) {
    if (!(step[a] > r.threshold)) continue;
    if (!coarse.empty()) coarse += ", ";
    coarse += 'g';
    coarse += "xyz"[a];
  }
  if (!coarse.empty()) {
    r.status = CheckStatus::kFail;
    r.reason = strf(
        "%s quantised to %.3f °/s, %.1f× the declared LSB %.4f °/s: the firmware truncates (a "
        "float→int "
        "cast?); the mean can be off by up to %.2f °/s — fix the firmware and redo",
        coarse.c_str(), r.value, r.value / t.lsb_dps, t.lsb_dps, r.value / 2);
  } else if (r.value == 0) {
    r.status = CheckStatus::kPass;
    r.reason = "no quantisation visible: the readings are finer than 1e-5 °/s";
  } else {
    r.status = CheckStatus::kPass;
    r.reason = strf("step %.4f °/s (%.2f LSB)", r.value, r.value / t.lsb_dps);
  }
  return r;
}

}  // namespace gyrocal
