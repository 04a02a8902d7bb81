#include "core/sample_timing.hpp"

#include <algorithm>
#include <cmath>

namespace gyrocal {

SampleTiming::SampleTiming(double nominal_rate_hz) {
  if (nominal_rate_hz > 0) nominal_dt_ = 1.0 / nominal_rate_hz;
}

void SampleTiming::count_gap(double dt) {
  if (dt > 1.5 * nominal_dt_) gaps_ += std::llround(dt / nominal_dt_) - 1;
}

void SampleTiming::add(double t) {
  if (n_ == 0) {
    t_first_ = t;
  } else {
    const double dt = t - t_last_;
    if (nominal_dt_ > 0) {
      count_gap(dt);
    } else {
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
  t_last_ = t;
  ++n_;
}

double SampleTiming::rate_hz() const {
  const double d = duration_s();
  return d > 0 ? static_cast<double>(n_ - 1) / d : 0;
}

}  // namespace gyrocal
