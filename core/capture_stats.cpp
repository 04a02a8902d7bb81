#include "core/capture_stats.hpp"

#include <algorithm>
#include <cmath>

namespace gyrocal {

void BlockingSem::add(double x) {
  for (Level& level : levels_) {
    level.stats.add(x);
    if (!level.has_carry) {
      level.carry = x;
      level.has_carry = true;
      return;
    }
    x = 0.5 * (level.carry + x);
    level.has_carry = false;
  }
}

double BlockingSem::std() const {
  return std::sqrt(levels_[0].stats.variance());
}

double BlockingSem::sem() const {
  double sem = 0;
  for (const Level& level : levels_) {
    const int64_t n = level.stats.count();
    if (n < kMinBlocks && &level != &levels_[0]) break;
    if (n < 2) break;
    sem = std::max(sem, std::sqrt(level.stats.variance() / static_cast<double>(n)));
  }
  return sem;
}

CaptureStats::CaptureStats(const CaptureOptions& options, const Channels& channels)
    : options_(options), channels_(channels) {
  if (options_.nominal_rate_hz > 0) nominal_dt_ = 1.0 / options_.nominal_rate_hz;
}

void CaptureStats::count_gap(double dt) {
  if (dt > 1.5 * nominal_dt_) gaps_ += std::llround(dt / nominal_dt_) - 1;
}

void CaptureStats::add(const Sample& s) {
  if (n_ == 0) {
    t_first_ = s.t_s;
  } else {
    const double dt = s.t_s - t_last_;
    if (nominal_dt_ > 0) {
      count_gap(dt);
    } else {
      // Without a declared rate, the median of the first intervals sets it; they are then
      // checked against it like every later one.
      first_dts_[first_dt_count_++] = dt;
      if (first_dt_count_ == static_cast<int>(first_dts_.size())) {
        std::array<double, 15> sorted = first_dts_;
        std::nth_element(sorted.begin(), sorted.begin() + 7, sorted.end());
        nominal_dt_ = sorted[7];
        if (nominal_dt_ > 0)
          for (double d : first_dts_) count_gap(d);
      }
    }
  }
  t_last_ = s.t_s;
  ++n_;
  for (int i = 0; i < 3; ++i) {
    gyro_[i].add(s.gyro_dps[i]);
    if (std::abs(s.gyro_dps[i]) >= options_.full_scale_dps) ++saturated_[i];
  }
  if (channels_.accel)
    for (int i = 0; i < 3; ++i) accel_[i].add(s.accel_g[i]);
  if (channels_.temp) temp_.add(s.temp_c);
}

CaptureSummary CaptureStats::summary() const {
  CaptureSummary out;
  out.n = n_;
  out.duration_s = n_ > 0 ? t_last_ - t_first_ : 0;
  out.rate_hz = out.duration_s > 0 ? static_cast<double>(n_ - 1) / out.duration_s : 0;
  out.gaps = gaps_;
  for (int i = 0; i < 3; ++i) {
    out.mean_dps[i] = gyro_[i].mean();
    out.std_dps[i] = gyro_[i].std();
    out.sem_dps[i] = gyro_[i].sem();
  }
  out.saturated = saturated_;
  if (channels_.temp && n_ > 0) out.temp_mean_c = temp_.mean();
  if (channels_.accel && n_ > 0)
    out.accel_mean_g = Eigen::Vector3d(accel_[0].mean(), accel_[1].mean(), accel_[2].mean());
  return out;
}

}  // namespace gyrocal
