// Decimation of a three-axis stream by a whole factor D through a cascade of N moving
// averages of D samples (a CIC filter, here in its non-recursive form so that floating point
// does not accumulate in integrators): one output every D inputs,
//
//   y_m = Σ_{k=0}^{N(D−1)} h_k · x_{mD−k},   h = (box_D / D)^{*N}   (unit gain at 0 Hz)
//
// with the response H(f) = [sin(πfD/f_s) / (D·sin(πf/f_s))]^N. Its zeros sit on every
// multiple of the output rate f_s/D, where the aliases of the lowest output frequencies come
// from: with N = 4, an input line within 20 % of the output rate of such a multiple reaches
// the output at least 48 dB weaker than a line at its alias frequency would, while up to 20 %
// of the output rate the passband droops by at most 24 % in amplitude, which response() lets
// a spectrum divide out. The cost is N multiply-adds per input sample and axis, whatever D.
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <vector>

namespace gyrocal {

class Decimator {
 public:
  static constexpr size_t kOrder = 4;  // N

  explicit Decimator(int factor);
  int factor() const { return factor_; }
  // The next output, once `x` completes one; the first few outputs, whose sums would reach
  // back before the first input (N(D−1)/D of them, rounded up), are never given.
  std::optional<Eigen::Vector3d> add(const Eigen::Vector3d& x);
  // |H| at `f_over_rate` = f / f_s (input rate), for correcting the passband.
  double response(double f_over_rate) const;

 private:
  int factor_;
  std::vector<double> weights_;                  // [phase n mod D][output ahead 0 … N−1]
  std::array<Eigen::Vector3d, kOrder> pending_;  // the outputs in the making, a ring
  int phase_ = 0;
  size_t next_ = 0;      // ring slot of the output the next phase-0 input completes
  int64_t emitted_ = 0;  // outputs completed so far, given or not
  int64_t first_whole_ = 0;
};

}  // namespace gyrocal
