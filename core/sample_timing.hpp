// Sample timing of a capture: count, duration, measured rate and missing samples. An interval
// longer than 1.5 nominal intervals counts round(dt / nominal) − 1 missing samples. Without a
// declared rate, the median of the first 15 intervals sets the nominal one (they are then
// checked against it like every later interval).
#pragma once

#include <array>
#include <cstdint>

namespace gyrocal {

class SampleTiming {
 public:
  explicit SampleTiming(double nominal_rate_hz = 0);
  void add(double t_s);

  int64_t count() const { return n_; }
  int64_t gaps() const { return gaps_; }
  double duration_s() const { return n_ > 0 ? t_last_ - t_first_ : 0; }
  double t_first_s() const { return t_first_; }
  double rate_hz() const;

 private:
  void count_gap(double dt);

  int64_t n_ = 0;
  double t_first_ = 0, t_last_ = 0;
  double nominal_dt_ = 0;
  std::array<double, 15> first_dts_{};
  int first_dt_count_ = 0;
  int64_t gaps_ = 0;
};

}  // namespace gyrocal
