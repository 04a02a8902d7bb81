#include "core/dsp/decimator.hpp"

#include <cmath>
#include <numbers>

namespace gyrocal {

Decimator::Decimator(int factor) : factor_(factor) {
  // h: the box of D samples convolved with itself N times, scaled to unit sum.
  std::vector<double> h{1.0};
  for (size_t order = 0; order < kOrder; ++order) {
    std::vector<double> next(h.size() + static_cast<size_t>(factor_) - 1, 0.0);
    for (size_t i = 0; i < h.size(); ++i)
      for (int j = 0; j < factor_; ++j) next[i + static_cast<size_t>(j)] += h[i] / factor_;
    h = std::move(next);
  }
  // Input n = qD + p feeds output q + j with the tap k = (q + j)·D − n = jD − p, for every j
  // that puts k inside h; output q is complete once its k = 0 tap (p = 0) is in. The output the
  // next p = 0 input completes is q at p = 0 and q + 1 after it: counted from that one, every
  // input feeds the N outputs 0 … N−1 ahead (some with weight 0 when D < N).
  weights_.assign(static_cast<size_t>(factor_) * kOrder, 0.0);
  for (int p = 0; p < factor_; ++p)
    for (int j = 0; j <= static_cast<int>(kOrder); ++j) {
      const int k = j * factor_ - p, ahead = p == 0 ? j : j - 1;
      if (k >= 0 && static_cast<size_t>(k) < h.size() && ahead < static_cast<int>(kOrder))
        weights_[static_cast<size_t>(p) * kOrder + static_cast<size_t>(ahead)] =
            h[static_cast<size_t>(k)];
    }
  // Output m sums inputs back to mD − N(D−1): the first ones would reach before input 0.
  first_whole_ = (static_cast<int64_t>(kOrder) * (factor_ - 1) + factor_ - 1) / factor_;
  pending_.fill(Eigen::Vector3d::Zero());
}

std::optional<Eigen::Vector3d> Decimator::add(const Eigen::Vector3d& x) {
  const double* w = &weights_[static_cast<size_t>(phase_) * kOrder];
  for (size_t ahead = 0; ahead < kOrder; ++ahead) {
    size_t slot = next_ + ahead;
    if (slot >= kOrder) slot -= kOrder;
    pending_[slot] += w[ahead] * x;
  }
  std::optional<Eigen::Vector3d> out;
  if (phase_ == 0) {
    // This input closed output `next_`: hand it out (once whole); its slot starts the output
    // N − 1 ahead of the next one.
    if (emitted_ >= first_whole_) out = pending_[next_];
    ++emitted_;
    pending_[next_].setZero();
    next_ = next_ + 1 == kOrder ? 0 : next_ + 1;
  }
  phase_ = phase_ + 1 == factor_ ? 0 : phase_ + 1;
  return out;
}

double Decimator::response(double f_over_rate) const {
  const double x = std::numbers::pi * f_over_rate;
  if (std::abs(std::sin(x)) < 1e-300) return 1.0;
  return std::pow(std::abs(std::sin(factor_ * x) / (factor_ * std::sin(x))),
                  static_cast<double>(kOrder));
}

}  // namespace gyrocal
