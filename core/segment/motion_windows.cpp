#include "core/segment/motion_windows.hpp"

#include <algorithm>
#include <cmath>

#include "core/base/units.hpp"

namespace gyrocal {

namespace {

constexpr double kWindowS = 0.25;
constexpr size_t kMinWindowSamples = 10;
// A window scattering more than this many times the recording's quietest (its noise) moves.
constexpr double kCalmFactor = 4;
// A still window reads less than this part of the plan's slowest rate once the bias is out;
// a turning one within this part of one of the plan's rates (a MEMS gyro's scale tolerance
// and a record player's speed error are a few percent).
constexpr double kStillFraction = 0.1;
constexpr double kTurningTolerance = 0.3;
// Turning steadily: the gyro scatters within its noise and this part of the rate (a motor's
// ripple of a percent or two).
constexpr double kRippleFraction = 0.03;

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  const auto k = static_cast<size_t>(p * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
  return v[k];
}

// The window's means and scatters; groups a sample lacks (NaN) are skipped.
MotionWindow window_of(std::span<const Sample> samples, size_t first, size_t end, bool accel) {
  MotionWindow w;
  w.first = first;
  w.end = end;
  w.t0_s = samples[first].t_s;
  w.t1_s = samples[end - 1].t_s;
  Eigen::Vector3d gs = Eigen::Vector3d::Zero(), gss = gs, as = gs, ass = gs;
  double gn = 0, an = 0;
  for (size_t i = first; i < end; ++i) {
    const Sample& s = samples[i];
    if (has_reading(s.gyro_dps)) {
      gs += s.gyro_dps;
      gss += s.gyro_dps.cwiseAbs2();
      ++gn;
    }
    if (accel && has_reading(s.accel_g)) {
      as += s.accel_g;
      ass += s.accel_g.cwiseAbs2();
      ++an;
    }
  }
  auto scatter = [](const Eigen::Vector3d& sum, const Eigen::Vector3d& squares, double n) {
    if (n < 2) return 0.0;
    const Eigen::Vector3d mean = sum / n;
    return std::sqrt(std::max(0.0, (squares / n - mean.cwiseAbs2()).sum() * n / (n - 1)));
  };
  if (gn > 0) w.gyro_mean_dps = gs / gn;
  w.gyro_scatter_dps = gn >= 2 ? scatter(gs, gss, gn) : HUGE_VAL;
  if (an >= 2) {
    w.accel_mean_g = as / an;
    w.accel_scatter_g = scatter(as, ass, an);
  }
  return w;
}

// The gyro's bias: the reading the calm windows share across the most separate stretches of
// the recording (the cube still at every placement). A turning placement's windows agree too,
// but in one stretch each, and read the plan's rate: only windows reading under half the
// slowest rate are candidates (no gyro's bias comes near 100 °/s).
std::optional<Eigen::Vector3d> still_bias(const std::vector<MotionWindow>& windows,
                                          const std::vector<bool>& calm, double slowest_dps) {
  std::vector<size_t> candidates;
  for (size_t i = 0; i < windows.size(); ++i)
    if (calm[i] && windows[i].gyro_mean_dps.norm() < 0.5 * slowest_dps) candidates.push_back(i);
  if (candidates.empty()) return std::nullopt;
  const double radius = std::max(3.0, 0.03 * slowest_dps);
  const size_t step = std::max<size_t>(1, candidates.size() / 400);
  size_t best_runs = 0, best_members = 0, best = candidates.front();
  for (size_t k = 0; k < candidates.size(); k += step) {
    const Eigen::Vector3d centre = windows[candidates[k]].gyro_mean_dps;
    size_t runs = 0, members = 0, last = 0;
    for (size_t i : candidates) {
      if ((windows[i].gyro_mean_dps - centre).norm() > radius) continue;
      if (members == 0 || i > last + 2) ++runs;
      ++members;
      last = i;
    }
    if (runs > best_runs || (runs == best_runs && members > best_members)) {
      best_runs = runs;
      best_members = members;
      best = candidates[k];
    }
  }
  // The median of the cluster's members, axis by axis.
  const Eigen::Vector3d centre = windows[best].gyro_mean_dps;
  std::vector<double> axis[3];
  for (size_t i : candidates)
    if ((windows[i].gyro_mean_dps - centre).norm() <= radius)
      for (int a = 0; a < 3; ++a) axis[a].push_back(windows[i].gyro_mean_dps[a]);
  return Eigen::Vector3d(percentile(axis[0], 0.5), percentile(axis[1], 0.5),
                         percentile(axis[2], 0.5));
}

}  // namespace

std::vector<double> plan_rates_dps(const Plan& plan) {
  std::vector<double> rates;
  for (const Step& step : plan.steps) {
    if (step.role == StepRole::kStatic) continue;
    const double rate = step.rpm.value_or(plan.turntable.rpm) * kDpsPerRpm;
    if (std::none_of(rates.begin(), rates.end(),
                     [&](double r) { return std::abs(r - rate) < 1e-9 * rate; }))
      rates.push_back(rate);
  }
  return rates;
}

MotionWindows motion_windows(std::span<const Sample> samples, const Plan& plan,
                             const Channels& channels) {
  MotionWindows out;
  if (samples.size() < 2) return out;
  const double span_s = samples.back().t_s - samples.front().t_s;
  const double period_s = span_s > 0 ? span_s / static_cast<double>(samples.size() - 1) : 0;
  out.window_s = std::max(kWindowS, static_cast<double>(kMinWindowSamples) * period_s);
  // Cut: a window ends after window_s, or where the stamps jump (a gap in the recording).
  for (size_t first = 0; first < samples.size();) {
    size_t end = first + 1;
    while (end < samples.size() && samples[end].t_s - samples[first].t_s < out.window_s &&
           !(samples[end].t_s - samples[end - 1].t_s > 10 * period_s + 1e-9))
      ++end;
    if (end - first >= 2) out.windows.push_back(window_of(samples, first, end, channels.accel));
    first = end;
  }
  std::vector<double> gyro_scatter, accel_scatter;
  for (const MotionWindow& w : out.windows) {
    gyro_scatter.push_back(w.gyro_scatter_dps);
    if (w.accel_mean_g) accel_scatter.push_back(w.accel_scatter_g);
  }
  const std::vector<double> rates = plan_rates_dps(plan);
  const double slowest = rates.empty() ? 200.0 : *std::min_element(rates.begin(), rates.end());
  // The recording's noise: its quietest windows' scatter (a tenth of them at least are still).
  const double gyro_floor = percentile(gyro_scatter, 0.1);
  const double accel_floor = percentile(accel_scatter, 0.1);
  const double gyro_calm = kCalmFactor * gyro_floor + 1e-3 * slowest;
  const double accel_calm = kCalmFactor * accel_floor + 2e-3;
  std::vector<bool> calm(out.windows.size());
  for (size_t i = 0; i < out.windows.size(); ++i) {
    const MotionWindow& w = out.windows[i];
    calm[i] =
        w.gyro_scatter_dps <= gyro_calm && (!w.accel_mean_g || w.accel_scatter_g <= accel_calm);
  }
  const auto bias = still_bias(out.windows, calm, slowest);
  out.bias_measured = bias.has_value();
  out.bias_dps = bias.value_or(Eigen::Vector3d::Zero());
  for (size_t i = 0; i < out.windows.size(); ++i) {
    MotionWindow& w = out.windows[i];
    w.rate_dps = w.gyro_mean_dps - out.bias_dps;
    const double rate = w.rate_dps.norm();
    if (calm[i] && rate < kStillFraction * slowest) {
      w.motion = Motion::kStill;
      continue;
    }
    const bool at_a_plan_rate = std::any_of(rates.begin(), rates.end(), [&](double r) {
      return std::abs(rate - r) < kTurningTolerance * r;
    });
    if (at_a_plan_rate && w.gyro_scatter_dps <= gyro_calm + kRippleFraction * rate)
      w.motion = Motion::kTurning;
  }
  return out;
}

}  // namespace gyrocal
