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
    : options_(options), channels_(channels), timing_(options.nominal_rate_hz) {}

void CaptureStats::add(const Sample& s) {
  if (options_.keep_tail && timing_.count() == 0) {
    // Room for kTailS seconds at the declared rate (or 1 kHz when it is unknown).
    const double rate = options_.nominal_rate_hz > 0 ? options_.nominal_rate_hz : 1000;
    tail_capacity_ = static_cast<size_t>(kTailS * rate) + 2;
    tail_.reserve(std::min<size_t>(tail_capacity_, 1 << 16));
  }
  timing_.add(s.t_s);
  if (!options_.keep_tail) {
    // Nothing to keep: trimming is off.
  } else if (tail_.size() < tail_capacity_) {
    tail_.push_back({s.t_s, s.gyro_dps});
  } else {
    tail_[tail_head_] = {s.t_s, s.gyro_dps};
    if (++tail_head_ == tail_capacity_) tail_head_ = 0;
  }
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
  const int64_t n = timing_.count();
  out.n = n;
  out.duration_s = timing_.duration_s();
  out.rate_hz = timing_.rate_hz();
  out.gaps = timing_.gaps();
  for (int i = 0; i < 3; ++i) {
    out.mean_dps[i] = gyro_[i].mean();
    out.std_dps[i] = gyro_[i].std();
    out.sem_dps[i] = gyro_[i].sem();
  }
  out.saturated = saturated_;
  if (channels_.temp && n > 0) out.temp_mean_c = temp_.mean();
  if (channels_.accel && n > 0)
    out.accel_mean_g = Eigen::Vector3d(accel_[0].mean(), accel_[1].mean(), accel_[2].mean());
  return out;
}

std::optional<CaptureSummary> CaptureStats::summary_over_whole_periods(double period_s) const {
  const double span = timing_.duration_s();
  if (!options_.keep_tail || !(period_s > 0) || period_s > kTailS || span < period_s)
    return std::nullopt;
  const double end = timing_.t_first_s() + std::floor(span / period_s) * period_s;
  Eigen::Vector3d tail_sum = Eigen::Vector3d::Zero();
  int64_t tail_n = 0;
  for (const TailSample& t : tail_)
    if (t.t_s >= end) {
      tail_sum += t.gyro_dps;
      ++tail_n;
    }
  const int64_t kept = timing_.count() - tail_n;
  if (kept < 2) return std::nullopt;
  CaptureSummary out = summary();
  const auto n = static_cast<double>(timing_.count());
  out.mean_dps = (n * out.mean_dps - tail_sum) / static_cast<double>(kept);
  out.trimmed_to_s = end - timing_.t_first_s();
  return out;
}

}  // namespace gyrocal
