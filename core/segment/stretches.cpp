#include "core/segment/stretches.hpp"

#include <cmath>

#include "core/base/units.hpp"

namespace gyrocal {

namespace {

// One turning stretch keeps its direction within this and its rate within this part.
constexpr double kSameDirectionDeg = 3;
constexpr double kSameRateFraction = 0.05;
// Interruptions kept inside a stretch, and the shortest stretches kept.
constexpr double kTurningGapS = 2, kStillGapS = 1;
constexpr double kSameGravityDeg = 2;
constexpr double kMinTurningS = 2, kMinStillS = 0.5;

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double c = a.normalized().dot(b.normalized());
  return std::acos(std::clamp(c, -1.0, 1.0)) * kDegPerRad;
}

// Windows joined: the sums the means come from.
struct Run {
  Motion motion;
  size_t first_window, last_window;
  Eigen::Vector3d rate_sum = Eigen::Vector3d::Zero(), accel_sum = Eigen::Vector3d::Zero();
  size_t windows = 0, accel_windows = 0;
  Eigen::Vector3d rate() const { return rate_sum / static_cast<double>(windows); }
  std::optional<Eigen::Vector3d> accel() const {
    if (accel_windows == 0) return std::nullopt;
    return Eigen::Vector3d(accel_sum / static_cast<double>(accel_windows));
  }
  void add(const MotionWindow& w, size_t index) {
    last_window = index;
    rate_sum += w.rate_dps;
    ++windows;
    if (w.accel_mean_g) {
      accel_sum += *w.accel_mean_g;
      ++accel_windows;
    }
  }
  void absorb(const Run& later) {
    last_window = later.last_window;
    rate_sum += later.rate_sum;
    accel_sum += later.accel_sum;
    windows += later.windows;
    accel_windows += later.accel_windows;
  }
};

// Whether `w` goes on the turning or still run `r`: a still one while gravity stays where it
// is (a cube turned over between two windows is another placement).
bool continues(const Run& r, const MotionWindow& w) {
  if (w.motion != r.motion) return false;
  if (r.motion == Motion::kStill) {
    const auto g = r.accel();
    return !g || !w.accel_mean_g || angle_deg(*g, *w.accel_mean_g) < kSameGravityDeg;
  }
  const Eigen::Vector3d rate = r.rate();
  return angle_deg(rate, w.rate_dps) < kSameDirectionDeg &&
         std::abs(w.rate_dps.norm() - rate.norm()) < kSameRateFraction * rate.norm();
}

// Whether two runs of one kind, `gap_s` apart, are one stretch interrupted.
bool joins(const Run& a, const Run& b, double gap_s) {
  if (a.motion != b.motion) return false;
  if (a.motion == Motion::kTurning)
    return gap_s <= kTurningGapS && angle_deg(a.rate(), b.rate()) < kSameDirectionDeg &&
           std::abs(a.rate().norm() - b.rate().norm()) < kSameRateFraction * a.rate().norm();
  const auto ga = a.accel(), gb = b.accel();
  return gap_s <= kStillGapS && (!ga || !gb || angle_deg(*ga, *gb) < kSameGravityDeg);
}

}  // namespace

std::vector<Stretch> stretches_of(const MotionWindows& mw, double settle_max_s) {
  const std::vector<MotionWindow>& w = mw.windows;
  auto seconds = [&](const Run& r) { return w[r.last_window].t1_s - w[r.first_window].t0_s; };
  // Consecutive windows of one kind (and one rate), then the shortest runs left out: a touch
  // on the platter turns it slower for a moment, which is no stretch of its own.
  std::vector<Run> raw;
  for (size_t i = 0; i < w.size(); ++i) {
    if (w[i].motion == Motion::kMoving) continue;
    if (!raw.empty() && raw.back().last_window + 1 == i && continues(raw.back(), w[i])) {
      raw.back().add(w[i], i);
      continue;
    }
    Run r{.motion = w[i].motion, .first_window = i, .last_window = i};
    r.add(w[i], i);
    raw.push_back(r);
  }
  std::erase_if(raw, [&](const Run& r) {
    return seconds(r) < (r.motion == Motion::kTurning ? kMinTurningS : kMinStillS);
  });
  // Runs of one kind with a brief interruption between them: one stretch.
  std::vector<Run> runs;
  for (const Run& r : raw) {
    if (!runs.empty() &&
        joins(runs.back(), r, w[r.first_window].t0_s - w[runs.back().last_window].t1_s)) {
      runs.back().absorb(r);
      continue;
    }
    runs.push_back(r);
  }
  std::vector<Stretch> out;
  for (const Run& r : runs) {
    Stretch s;
    s.motion = r.motion;
    s.first = w[r.first_window].first;
    s.end = w[r.last_window].end;
    s.t0_s = w[r.first_window].t0_s;
    s.t1_s = w[r.last_window].t1_s;
    s.accel_mean_g = r.accel();
    if (r.motion == Motion::kTurning) {
      s.rate_dps = r.rate().norm();
      s.rate_direction = r.rate().normalized();
    }
    if (s.motion == Motion::kTurning && !out.empty() && out.back().motion == Motion::kStill &&
        s.t0_s - out.back().t1_s <= settle_max_s + 2)
      s.still_before = out.size() - 1;
    out.push_back(s);
  }
  return out;
}

}  // namespace gyrocal
