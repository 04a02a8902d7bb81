#include "core/checks/line_free_mean.hpp"

#include <Eigen/QR>
#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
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

namespace {

using Block = DecimatedSeries::Block;

// The series' power at `hz` summed over the axes, its mean removed: the periodogram whose
// main lobe, 2/span wide, peaks at a line's frequency.
double power_at(const std::vector<Block>& blocks, const Eigen::Vector3d& mean, double t0,
                double hz) {
  std::array<std::complex<double>, 3> sum{};
  const double w = 2 * std::numbers::pi * hz;
  for (const Block& b : blocks) {
    const std::complex<double> e = std::polar(1.0, -w * (b.t_s - t0));
    for (int axis = 0; axis < 3; ++axis) sum[axis] += (b.gyro_dps[axis] - mean[axis]) * e;
  }
  return std::norm(sum[0]) + std::norm(sum[1]) + std::norm(sum[2]);
}

// The frequency of the periodogram's highest point within two main-lobe half-widths of
// `hz`: a grid of a twentieth of the lobe, then golden-section search about the best point.
double refined_hz(const std::vector<Block>& blocks, const Eigen::Vector3d& mean, double t0,
                  double span_s, double hz) {
  const double lobe_hz = 1 / span_s;
  constexpr int kGrid = 40;
  double best = hz, best_power = -1;
  for (int i = -kGrid; i <= kGrid; ++i) {
    const double f = hz + 2 * lobe_hz * i / kGrid;
    if (!(f > 0)) continue;
    const double p = power_at(blocks, mean, t0, f);
    if (p > best_power) best = f, best_power = p;
  }
  double lo = std::max(best - 2 * lobe_hz / kGrid, 1e-9 * hz), hi = best + 2 * lobe_hz / kGrid;
  const double g = (std::sqrt(5.0) - 1) / 2;
  double a = hi - g * (hi - lo), b = lo + g * (hi - lo);
  double pa = power_at(blocks, mean, t0, a), pb = power_at(blocks, mean, t0, b);
  for (int it = 0; it < 30; ++it) {
    if (pa > pb) {
      hi = b, b = a, pb = pa;
      a = hi - g * (hi - lo);
      pa = power_at(blocks, mean, t0, a);
    } else {
      lo = a, a = b, pa = pb;
      b = lo + g * (hi - lo);
      pb = power_at(blocks, mean, t0, b);
    }
  }
  return 0.5 * (lo + hi);
}

}  // namespace

LineFreeMean line_free_mean(const DecimatedSeries& series, std::span<const double> line_hz) {
  const auto& blocks = series.blocks();
  LineFreeMean out;
  if (blocks.size() < 2) return out;
  const double t0 = blocks.front().t_s;
  const double span_s = blocks.back().t_s - t0;
  Eigen::Vector3d plain = Eigen::Vector3d::Zero();
  for (const Block& b : blocks) plain += b.gyro_dps;
  plain /= static_cast<double>(blocks.size());
  for (double hz : line_hz)
    if (hz * span_s >= 2) out.line_hz.push_back(refined_hz(blocks, plain, t0, span_s, hz));
  const auto n = static_cast<Eigen::Index>(blocks.size());
  const auto lines = static_cast<Eigen::Index>(out.line_hz.size());
  // Sinusoids and rates with their means removed: the constant then drops out, and a line
  // whose period the block length divides (its column constant) centres to nothing and is
  // dropped by the rank-revealing solve instead of taking the constant's place.
  Eigen::MatrixXd design(n, 2 * lines);
  Eigen::MatrixXd rates(n, 3);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double t = blocks[static_cast<size_t>(i)].t_s - t0;
    for (Eigen::Index k = 0; k < lines; ++k) {
      const double phase = 2 * std::numbers::pi * out.line_hz[static_cast<size_t>(k)] * t;
      design(i, 2 * k) = std::sin(phase);
      design(i, 2 * k + 1) = std::cos(phase);
    }
    rates.row(i) = (blocks[static_cast<size_t>(i)].gyro_dps - plain).transpose();
  }
  Eigen::MatrixXd residual = rates;
  // A column that centres to (almost) nothing is a line the blocks sample as a constant: it
  // cannot be told from the constant and is left out (a rank-revealing solve would not drop
  // it when every column is that small).
  std::vector<Eigen::Index> kept;
  Eigen::RowVectorXd all_means = design.colwise().mean();
  for (Eigen::Index c = 0; c < design.cols(); ++c) {
    const double rms = std::sqrt((design.col(c).array() - all_means[c]).square().mean());
    if (rms > 1e-3) kept.push_back(c);
  }
  if (!kept.empty()) {
    Eigen::MatrixXd used(n, static_cast<Eigen::Index>(kept.size()));
    Eigen::RowVectorXd column_means(used.cols());
    for (size_t c = 0; c < kept.size(); ++c) {
      const auto col = static_cast<Eigen::Index>(c);
      used.col(col) = design.col(kept[c]).array() - all_means[kept[c]];
      column_means[col] = all_means[kept[c]];
    }
    design = std::move(used);
    const Eigen::MatrixXd coefficients = design.colPivHouseholderQr().solve(rates);
    if (coefficients.allFinite()) {
      // The lines' own mean over the window: what a plain mean keeps of them.
      out.leak_dps = (column_means * coefficients).transpose();
      residual = rates - design * coefficients;
    }
  }
  for (int axis = 0; axis < 3; ++axis) {
    BlockingSem blocking;
    for (Eigen::Index i = 0; i < n; ++i) blocking.add(residual(i, axis));
    out.sem_dps[axis] = blocking.sem();
  }
  return out;
}

}  // namespace gyrocal
