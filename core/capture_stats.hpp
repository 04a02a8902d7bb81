// Streaming statistics of one capture: bounded memory, O(1) amortised cost per sample.
//
// The standard error of the mean must hold for correlated data (a speed ripple, a wandering
// bias): 1/√n would make it look many times too small. It uses Flyvbjerg–Petersen blocking:
// level k holds the running variance of the means of consecutive blocks of 2^k samples, and
// the SEM at level k is sqrt(var_k / n_k). For independent samples every level agrees; any
// correlation makes the coarser levels larger. The reported SEM is the largest level that
// still has at least kMinBlocks blocks: conservative where the data are correlated, exact
// where they are not.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "core/sample.hpp"
#include "core/sample_timing.hpp"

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
  // Set when the mean was taken over a whole number of periods of a spectral line: the time
  // it then spans (the first sample to the window's end).
  std::optional<double> trimmed_to_s;
};

// Running mean and variance (Welford), exact for any order of magnitude of the data.
class RunningStats {
 public:
  void add(double x) {
    ++n_;
    const double d = x - mean_;
    mean_ += d / static_cast<double>(n_);
    m2_ += d * (x - mean_);
  }
  int64_t count() const { return n_; }
  double mean() const { return mean_; }
  double variance() const { return n_ > 1 ? m2_ / static_cast<double>(n_ - 1) : 0.0; }

 private:
  int64_t n_ = 0;
  double mean_ = 0, m2_ = 0;
};

// Flyvbjerg–Petersen blocking for one channel.
class BlockingSem {
 public:
  static constexpr int kLevels = 40;
  static constexpr int64_t kMinBlocks = 12;

  void add(double x);
  double mean() const { return levels_[0].stats.mean(); }
  double std() const;
  double sem() const;

 private:
  struct Level {
    RunningStats stats;
    double carry = 0;
    bool has_carry = false;
  };
  std::array<Level, kLevels> levels_{};
};

struct CaptureOptions {
  double nominal_rate_hz = 0;    // 0: estimated from the first intervals
  double full_scale_dps = 2000;  // readings at or beyond this are saturated
};

class CaptureStats {
 public:
  explicit CaptureStats(const CaptureOptions& options = {}, const Channels& channels = {});
  void add(const Sample& s);
  CaptureSummary summary() const;
  int64_t count() const { return timing_.count(); }

  // The summary with the gyro means taken over a whole number of periods of `period_s`, from
  // the first sample: a sinusoid of that period then leaves (almost) nothing in the mean. The
  // samples past the window's end are among the last kTailS seconds kept for this purpose;
  // empty when the capture is shorter than one period or the period longer than kTailS.
  static constexpr double kTailS = 10;
  std::optional<CaptureSummary> summary_over_whole_periods(double period_s) const;

 private:
  CaptureOptions options_;
  Channels channels_;
  std::array<BlockingSem, 3> gyro_{};
  std::array<RunningStats, 3> accel_{};
  RunningStats temp_;
  std::array<int64_t, 3> saturated_{0, 0, 0};
  SampleTiming timing_;
  // The last kTailS seconds of gyro readings (time, values) and the sum of all readings less
  // the first, for the trimmed mean.
  struct TailSample {
    double t_s;
    Eigen::Vector3d gyro_dps;
  };
  std::vector<TailSample> tail_;
  size_t tail_head_ = 0, tail_capacity_ = 0;
  Eigen::Vector3d first_ = Eigen::Vector3d::Zero(), sum_offsets_ = Eigen::Vector3d::Zero();
  double t_first_ = 0;
};

}  // namespace gyrocal
