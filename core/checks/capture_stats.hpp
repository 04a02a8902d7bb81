// Streaming statistics of one capture: bounded memory, O(1) amortised cost per sample.
//
// The standard error of the mean must hold for correlated data (a speed ripple, a wandering
// bias): 1/√n would make it look many times too small. It uses Flyvbjerg–Petersen blocking:
// level k holds the running variance of the means of consecutive blocks of 2^k samples, and
// the SEM at level k is sqrt(var_k / n_k). Coarser levels are needed only while the block
// means are still correlated, and a coarser level than needed is a noisier estimate of the
// same SEM. So the plateau is found as in Jonsson's automated blocking (Phys. Rev. E 98,
// 043304, 2018): the first level from which every coarser level's lag-1 autocorrelation is
// consistent with zero (Σ n_k ρ̂_k² below its χ² 99 % point), with the plateau level's
// remaining lag-1 correlation corrected for. When no level passes (a deterministic ripple or
// a drift keeps the block means correlated at every level), the largest level's SEM is
// reported: the honest bound when the plateau cannot be seen.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "core/base/sample.hpp"
#include "core/checks/line_free_mean.hpp"
#include "core/timing/sample_timing.hpp"

namespace gyrocal {

struct CaptureSummary {
  int64_t n = 0;
  double duration_s = 0;
  double rate_hz = 0;  // measured from the time stamps
  int64_t gaps = 0;    // samples missing, from intervals longer than 1.5 nominal
  Eigen::Vector3d mean_dps = Eigen::Vector3d::Zero();
  Eigen::Vector3d std_dps = Eigen::Vector3d::Zero();
  Eigen::Vector3d sem_dps = Eigen::Vector3d::Zero();
  std::array<int64_t, 3> saturated{0, 0, 0};
  std::optional<double> temp_mean_c;
  std::optional<Eigen::Vector3d> accel_mean_g;
  // The spectral lines' mean over the window, taken out of mean_dps (core/checks/
  // line_free_mean.hpp): set when the capture had lines.
  std::optional<Eigen::Vector3d> line_leak_dps;
  // Set when the mean was taken over a whole number of periods of a spectral line: the time
  // it then spans (the first sample to the window's end).
  std::optional<double> trimmed_to_s;
  // The first averaged sample on a clock the session's steps share (s): set by the capture
  // when it knows one (core/fit/bias_drift.hpp needs how far apart the steps are).
  std::optional<double> clock_start_s;

  // How long the mean spans.
  double averaged_s() const { return trimmed_to_s.value_or(duration_s); }
};

// Running mean and variance by sums shifted by the first value (the "shifted data" algorithm):
// as accurate as Welford's while the data stay near their first value, as a capture's do, and
// without a division per sample.
class RunningStats {
 public:
  void add(double x) {
    if (n_++ == 0) shift_ = x;
    const double d = x - shift_;
    s1_ += d;
    s2_ += d * d;
  }
  int64_t count() const { return n_; }
  double mean() const { return n_ > 0 ? shift_ + s1_ / static_cast<double>(n_) : 0.0; }
  double variance() const {
    if (n_ < 2) return 0.0;
    const double n = static_cast<double>(n_);
    return std::max(0.0, (s2_ - s1_ * s1_ / n) / (n - 1));
  }

 private:
  int64_t n_ = 0;
  double shift_ = 0, s1_ = 0, s2_ = 0;
};

// Flyvbjerg–Petersen blocking for one channel.
class BlockingSem {
 public:
  static constexpr int kLevels = 40;
  // Levels with fewer blocks are too noisy to test or to report.
  static constexpr int64_t kMinBlocks = 12;
  // The plateau test's size: a white-noise capture goes past level 0 once in a hundred.
  static constexpr double kPlateauConfidence = 0.99;

  void add(double x);
  double mean() const { return levels_[0].stats.mean(); }
  double std() const;
  double sem() const;
  // The first blocking level of the plateau (0: the samples themselves, 1/√n); none when the
  // block means stay correlated at every level that has kMinBlocks blocks.
  std::optional<int> plateau_level() const;

 private:
  // A level's running variance and lag-1 autocovariance, by sums shifted by its first value.
  struct Level {
    RunningStats stats;
    double shift = 0, previous = 0, lag_sum = 0;  // previous: the last value, shifted
    double carry = 0;
    bool has_carry = false;
    void add(double x);
    double lag1_correlation() const;
  };
  int usable_levels() const;
  std::array<Level, kLevels> levels_{};
};

struct CaptureOptions {
  double nominal_rate_hz = 0;    // 0: estimated from the first intervals
  double full_scale_dps = 2000;  // readings at or beyond this are saturated
  bool keep_tail = false;        // keep the last kTailS seconds for summary_over_whole_periods
};

class CaptureStats {
 public:
  explicit CaptureStats(const CaptureOptions& options = {}, const Channels& channels = {});
  void add(const Sample& s);
  CaptureSummary summary() const;
  int64_t count() const { return timing_.count(); }

  // The summary with the gyro means taken over a whole number of periods of `period_s`, from
  // the first sample: a sinusoid of that period then leaves (almost) nothing in the mean. The
  // samples past the window's end are among the last kTailS seconds kept for this purpose
  // (CaptureOptions::keep_tail); empty without them, when the capture is shorter than one
  // period or the period longer than kTailS.
  static constexpr double kTailS = 10;
  std::optional<CaptureSummary> summary_over_whole_periods(double period_s) const;

  // Per axis, the leak of sinusoids at `line_hz` into the gyro means and the SEM with them
  // removed (core/checks/line_free_mean.hpp): what summary() reports when the capture has no
  // lines.
  LineFreeMean without_lines(std::span<const double> line_hz) const {
    return line_free_mean(series_, line_hz);
  }

 private:
  CaptureOptions options_;
  Channels channels_;
  std::array<BlockingSem, 3> gyro_{};
  DecimatedSeries series_;
  std::array<RunningStats, 3> accel_{};
  RunningStats temp_;
  std::array<int64_t, 3> saturated_{0, 0, 0};
  SampleTiming timing_;
  // The last kTailS seconds of gyro readings (time, values), for the trimmed mean.
  struct TailSample {
    double t_s;
    Eigen::Vector3d gyro_dps;
  };
  std::vector<TailSample> tail_;
  size_t tail_head_ = 0, tail_capacity_ = 0;
};

}  // namespace gyrocal
