#include "core/checks/resolution_check.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "core/base/text.hpp"
#include "core/base/units.hpp"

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

double lattice_bias_bound_dps(double q_dps, double sigma_dps) {
  if (!(q_dps > 0)) return 0;
  const double ratio = sigma_dps / q_dps;
  return q_dps / std::numbers::pi *
         std::exp(-2 * std::numbers::pi * std::numbers::pi * ratio * ratio);
}

namespace {

std::string axis_list(const std::array<bool, 3>& which) {
  std::string out;
  for (int a = 0; a < 3; ++a) {
    if (!which[a]) continue;
    if (!out.empty()) out += ", ";
    out += 'g';
    out += kAxisNames[a];
  }
  return out;
}

// Against the datasheet: a step beyond resolution_fail_factor LSB fails.
CheckResult against_declared_lsb(const Eigen::Vector3d& step, double lsb, double factor) {
  CheckResult r;
  r.threshold = factor * lsb;
  r.value = step.maxCoeff();
  std::array<bool, 3> coarse{};
  for (int a = 0; a < 3; ++a) coarse[a] = step[a] > r.threshold;
  if (coarse[0] || coarse[1] || coarse[2]) {
    r.status = CheckStatus::kFail;
    r.reason = strf(
        "%s quantised to %.3f °/s, %.1f× the declared LSB %.4f °/s: the firmware truncates (a "
        "float→int cast?); the mean can be off by up to %.2f °/s — fix the firmware and redo",
        axis_list(coarse).c_str(), r.value, r.value / lsb, lsb, r.value / 2);
  } else if (r.value == 0) {
    r.status = CheckStatus::kPass;
    r.reason = "no quantisation visible: the readings are finer than 1e-5 °/s";
  } else {
    r.status = CheckStatus::kPass;
    r.reason = strf("step %.4f °/s (%.2f LSB)", r.value, r.value / lsb);
  }
  return r;
}

// No LSB declared: a lattice fails when the noise cannot average it out of the mean. The
// threshold reported is the coarsest step each axis's noise would still average to within its
// standard error (the smallest over the axes).
CheckResult against_the_noise(const Eigen::Vector3d& step, const Eigen::Vector3d& std_dps,
                              const Eigen::Vector3d& sem_dps) {
  CheckResult r;
  r.value = step.maxCoeff();
  r.threshold = std::numeric_limits<double>::infinity();
  std::array<bool, 3> coarse{};
  double worst_bound = 0, worst_std = 0;
  for (int a = 0; a < 3; ++a) {
    const double q = step[a];
    // The noise before quantisation is at least std − q/2 (|Q(x) − x| ≤ q/2, and Minkowski):
    // the readings' std alone over-states it when they sit on two or three levels.
    const double sigma = std::max(0.0, std_dps[a] - q / 2);
    // The bound rises with q: bisect for the step at which it reaches the SEM.
    double lo = 0, hi = std::max(1.0, 10 * sigma);
    for (int i = 0; i < 100; ++i) {
      const double mid = 0.5 * (lo + hi);
      (lattice_bias_bound_dps(mid, sigma) < sem_dps[a] ? lo : hi) = mid;
    }
    r.threshold = std::min(r.threshold, lo);
    if (!(q > 0)) continue;
    const double bound = lattice_bias_bound_dps(q, sigma);
    if (bound > sem_dps[a]) {
      coarse[a] = true;
      if (bound > worst_bound) {
        worst_bound = bound;
        worst_std = std_dps[a];
      }
    }
  }
  if (coarse[0] || coarse[1] || coarse[2]) {
    r.status = CheckStatus::kFail;
    r.reason = strf(
        "%s on a %.3f °/s lattice, the readings spread by only %.3f °/s: too little noise to "
        "average the lattice out, the mean can be off by up to %.3f °/s; the firmware truncates "
        "or rounds coarsely (a float→int cast?) — fix it and redo (or declare checks.lsb_dps)",
        axis_list(coarse).c_str(), r.value, worst_std, worst_bound);
  } else if (r.value == 0) {
    r.status = CheckStatus::kPass;
    r.reason = "no quantisation visible: the readings are finer than 1e-5 °/s";
  } else {
    r.status = CheckStatus::kPass;
    r.reason = strf("step %.4f °/s, averaged out by the noise (no LSB declared)", r.value);
  }
  return r;
}

}  // namespace

std::array<bool, 3> ResolutionCheck::constant() const {
  std::array<bool, 3> out{};
  for (int a = 0; a < 3; ++a) out[a] = n_ > 1 && min_step_[a] == 0;
  return out;
}

CheckResult ResolutionCheck::result(const CheckThresholds& t, const Eigen::Vector3d& std_dps,
                                    const Eigen::Vector3d& sem_dps) const {
  if (n_ < 16) {
    CheckResult r;
    r.reason = "too few readings to tell the resolution";
    return r;
  }
  const Eigen::Vector3d step = step_dps();
  CheckResult r = t.lsb_dps ? against_declared_lsb(step, *t.lsb_dps, t.resolution_fail_factor)
                            : against_the_noise(step, std_dps, sem_dps);
  const std::array<bool, 3> stuck = constant();
  if (!(stuck[0] || stuck[1] || stuck[2])) return r;
  const int a = stuck[0] ? 0 : stuck[1] ? 1 : 2;
  std::string reason = strf(
      "%s read one value (%.4f °/s) for all %lld readings: a stuck axis, or a resolution so "
      "coarse that the noise never crosses a step (the mean can be off by up to half of it) — "
      "check the sensor and its firmware, and redo",
      axis_list(stuck).c_str(), last_[a] == 0 ? 0.0 : last_[a], static_cast<long long>(n_));
  if (r.status == CheckStatus::kFail) reason = r.reason + "; " + reason;
  r.status = CheckStatus::kFail;
  r.reason = reason;
  return r;
}

}  // namespace gyrocal
