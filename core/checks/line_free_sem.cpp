#include "core/checks/line_free_sem.hpp"

#include <Eigen/QR>
#include <cmath>
#include <numbers>

#include "core/checks/capture_stats.hpp"

namespace gyrocal {

void DecimatedSeries::add(double t_s, const Eigen::Vector3d& gyro_dps) {
  partial_.t_s += t_s;
  partial_.gyro_dps += gyro_dps;
  if (++partial_n_ < block_length_) return;
  const auto n = static_cast<double>(partial_n_);
  blocks_.push_back({partial_.t_s / n, partial_.gyro_dps / n});
  partial_ = {};
  partial_n_ = 0;
  if (blocks_.size() < kMaxBlocks) return;
  for (size_t i = 0; i < kMaxBlocks / 2; ++i)
    blocks_[i] = {0.5 * (blocks_[2 * i].t_s + blocks_[2 * i + 1].t_s),
                  0.5 * (blocks_[2 * i].gyro_dps + blocks_[2 * i + 1].gyro_dps)};
  blocks_.resize(kMaxBlocks / 2);
  block_length_ *= 2;
}

Eigen::Vector3d line_free_sem(const DecimatedSeries& series, std::span<const double> line_hz) {
  const auto& blocks = series.blocks();
  if (blocks.size() < 2) return Eigen::Vector3d::Zero();
  const double t0 = blocks.front().t_s;
  const double span_s = blocks.back().t_s - t0;
  std::vector<double> fitted;
  for (double hz : line_hz)
    if (hz * span_s >= 2) fitted.push_back(hz);
  const auto n = static_cast<Eigen::Index>(blocks.size());
  Eigen::MatrixXd design(n, 1 + 2 * static_cast<Eigen::Index>(fitted.size()));
  Eigen::MatrixXd rates(n, 3);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double t = blocks[i].t_s - t0;
    design(i, 0) = 1;
    for (size_t k = 0; k < fitted.size(); ++k) {
      const double phase = 2 * std::numbers::pi * fitted[k] * t;
      design(i, 1 + 2 * k) = std::sin(phase);
      design(i, 2 + 2 * k) = std::cos(phase);
    }
    rates.row(i) = blocks[i].gyro_dps.transpose();
  }
  // Column pivoting: a line whose period the block length divides samples as a constant.
  const Eigen::MatrixXd residual = rates - design * design.colPivHouseholderQr().solve(rates);
  Eigen::Vector3d sem;
  for (int axis = 0; axis < 3; ++axis) {
    BlockingSem blocking;
    for (Eigen::Index i = 0; i < n; ++i) blocking.add(residual(i, axis));
    sem[axis] = blocking.sem();
  }
  return sem;
}

}  // namespace gyrocal
