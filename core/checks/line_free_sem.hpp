// The standard error of a capture's mean when the rate carries spectral lines (the platter's
// speed ripple, a motor's vibration). Blocking cannot see past a sinusoid: its block means
// stay correlated at every level, so BlockingSem falls back to its largest level, several
// times the noise's own SEM. A line is not noise to average down, though: along the platter
// axis the magnetometer's reference sees the same ripple over the same window, and across
// it the line is a deterministic leak of A/(ωT) at most. So the lines are regressed out of
// a decimated copy of the capture, and the residual's blocking SEM is the SEM of the mean.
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

// Per axis, the SEM of the mean of `series` once sinusoids at `line_hz` (each as a sine and a
// cosine, with a constant) are fitted and removed. Lines with fewer than two periods in the
// capture are left in (the fit cannot tell them from a drift). Zero without blocks.
Eigen::Vector3d line_free_sem(const DecimatedSeries& series, std::span<const double> line_hz);

}  // namespace gyrocal
