// A capture's mean and its standard error when the rate carries spectral lines (the platter's
// speed ripple, a motor's vibration).
//
// The mean: a plain average over a window that is not a whole number of a line's periods
// keeps a leak of up to A/(ωT) of it (0.004 °/s for a 0.4 °/s ripple at 45 rpm over 20 s).
// Along the platter axis that leak is real motion, but the magnetometer's reference does not
// share it: its rate is the least-squares slope of the field's angle, which weighs the
// window's ends little and leaks only about 12·A/(ω²T²). The gyro's mean and the reference
// would then disagree by more than either's error says. So the mean is the constant of a fit
// of sinusoids at the lines' frequencies: the rate without its lines, what the reference
// measures too.
//
// The SEM: blocking cannot see past a sinusoid (its block means stay correlated at every
// level, so BlockingSem falls back to its largest level, several times the noise's own SEM).
// The residual of the same fit has no line left, and its blocking SEM is the SEM of the mean.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <vector>

namespace gyrocal {

// The capture as means of consecutive blocks of samples, in bounded memory: when it holds
// kMaxBlocks blocks, neighbours merge and the block length doubles.
class DecimatedSeries {
 public:
  static constexpr size_t kMaxBlocks = 8192;

  struct Block {
    double t_s = 0;
    Eigen::Vector3d gyro_dps = Eigen::Vector3d::Zero();
  };

  void add(double t_s, const Eigen::Vector3d& gyro_dps);
  const std::vector<Block>& blocks() const { return blocks_; }
  int64_t samples_per_block() const { return block_length_; }

 private:
  std::vector<Block> blocks_;
  Block partial_;
  int64_t partial_n_ = 0, block_length_ = 1;
};

struct LineFreeMean {
  // The lines' mean over the window, per axis: a plain mean less this is the line-free one.
  Eigen::Vector3d leak_dps = Eigen::Vector3d::Zero();
  Eigen::Vector3d sem_dps = Eigen::Vector3d::Zero();
  std::vector<double> line_hz;  // the frequencies fitted, refined (those with two periods)
};

// Per axis, the leak and the SEM of `series` with sinusoids at `line_hz` (each a sine and
// a cosine) fitted and removed. Each frequency is first refined on the series itself: a
// spectrum's estimate is off by a fraction of its bin, and a sinusoid fitted 0.2 % off over
// 20 s still leaks a tenth of the line into the mean. Lines with fewer than two periods in the
// capture are left in (the fit cannot tell them from a drift). Zero without two blocks.
LineFreeMean line_free_mean(const DecimatedSeries& series, std::span<const double> line_hz);

}  // namespace gyrocal
