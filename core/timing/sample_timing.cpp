#include "core/timing/sample_timing.hpp"

#include <algorithm>
#include <cmath>

namespace gyrocal {

namespace {
// A third of the warm-up's ticks with a repeated stamp: the clock is coarser than the samples.
bool is_coarse(int64_t repeats, int ticks) {
  return ticks > 0 && 3 * repeats >= ticks;
}

// Samples missing in a gap, saturated: a stamp a thousand years on is a broken clock, and its
// count must neither overflow the conversion nor the running total.
int64_t samples_in(double intervals) {
  constexpr double kMaxSamples = 1e12;
  return std::llround(std::clamp(intervals, 0.0, kMaxSamples));
}
}  // namespace

SampleTiming::SampleTiming(double nominal_rate_hz) {
  if (nominal_rate_hz > 0 && std::isfinite(nominal_rate_hz)) declared_dt_ = 1.0 / nominal_rate_hz;
}

void SampleTiming::add_any(double t) {
  if (n_++ == 0) {
    t_first_ = t_last_ = t;
    ticks_ = 1;
    return;
  }
  const double dt = t - t_last_;
  if (!(dt >= 0)) {  // backwards (or not a number): counted, never an interval
    ++backwards_;
    return;
  }
  if (dt == 0) {
    ++repeated_;
    if (!decided_) ++warm_up_repeats_;
    return;
  }
  // The first sample of a new tick of the logger's clock.
  const int64_t index = n_ - 1;
  if (ticks_ < 2 && ++ticks_ == 2) {
    second_tick_index_ = index;
    second_tick_t_ = t;
  }
  last_tick_index_ = index;
  last_tick_t_ = t;
  t_last_ = t;
  if (decided_) {
    count_gap(dt);
    return;
  }
  first_dts_.at(static_cast<size_t>(first_dt_count_++)) = dt;
  if (first_dt_count_ == kWarmUp) decide_nominal();
}

void SampleTiming::decide_nominal() {
  const auto begin = first_dts_.begin(), end = begin + first_dt_count_;
  std::array<double, kWarmUp> sorted = first_dts_;
  const auto middle = sorted.begin() + first_dt_count_ / 2;
  std::nth_element(sorted.begin(), middle, sorted.begin() + first_dt_count_);
  median_dt_ = *middle;
  coarse_ = is_coarse(warm_up_repeats_, first_dt_count_);
  nominal_dt_ = declared_dt_ > 0 ? declared_dt_ : median_dt_;
  decided_ = true;
  for (auto d = begin; d != end; ++d) count_gap(*d);
}

void SampleTiming::count_gap(double dt) {
  if (coarse_) {
    if (dt > 1.5 * median_dt_) lost_s_ += dt - median_dt_;
  } else if (nominal_dt_ > 0 && dt > 1.5 * nominal_dt_) {
    gaps_ += samples_in(dt / nominal_dt_) - 1;
  }
}

SampleTiming SampleTiming::continued() const {
  SampleTiming later;
  later.declared_dt_ = declared_dt_;
  later.decided_ = decided_;
  later.coarse_ = coarse_;
  later.median_dt_ = median_dt_;
  later.nominal_dt_ = nominal_dt_;
  return later;
}

bool SampleTiming::append(const SampleTiming& later) {
  if (!decided_ || coarse_ || later.coarse_ || later.nominal_dt_ != nominal_dt_) return false;
  if (later.n_ == 0) return true;
  const double dt = later.t_first_ - t_last_;  // decided: this part has its samples
  if (!(dt > 0)) return false;
  count_gap(dt);
  last_tick_index_ = n_ + later.last_tick_index_;
  last_tick_t_ = later.last_tick_t_;
  if (later.last_tick_index_ < 0) {  // one sample: its own tick
    last_tick_index_ = n_;
    last_tick_t_ = later.t_first_;
  }
  n_ += later.n_;
  t_last_ = later.t_last_;
  repeated_ += later.repeated_;
  backwards_ += later.backwards_;
  gaps_ += later.gaps_;
  return true;
}

bool SampleTiming::coarse() const {
  return decided_ ? coarse_ : is_coarse(warm_up_repeats_, first_dt_count_);
}

int64_t SampleTiming::gaps() const {
  if (!decided_ && first_dt_count_ > 0) {
    SampleTiming judged = *this;  // a record shorter than the warm-up: judged on what it has
    judged.decide_nominal();
    return judged.gaps();
  }
  if (coarse_) return samples_in(lost_s_ * rate_hz());
  return gaps_;
}

double SampleTiming::coarse_rate_hz() const {
  if (last_tick_index_ > second_tick_index_ && last_tick_t_ > second_tick_t_)
    return static_cast<double>(last_tick_index_ - second_tick_index_) /
           (last_tick_t_ - second_tick_t_);
  const double span = t_last_ - t_first_;
  return span > 0 ? static_cast<double>(n_ - 1) / span : 0;
}

double SampleTiming::rate_hz() const {
  if (n_ < 2) return 0;
  if (coarse()) return coarse_rate_hz();
  const double span = t_last_ - t_first_;
  return span > 0 ? static_cast<double>(n_ - 1) / span : 0;
}

double SampleTiming::duration_s() const {
  if (n_ == 0) return 0;
  if (!coarse()) return t_last_ - t_first_;
  const double rate = rate_hz();
  return rate > 0 ? static_cast<double>(n_ - 1) / rate : 0;
}

}  // namespace gyrocal
