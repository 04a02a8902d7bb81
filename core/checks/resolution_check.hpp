// The effective resolution of the data: the lattice its values lie on. The step is the
// smallest non-zero difference between consecutive readings, confirmed on the capture's first
// 4096 readings (every difference a whole number of steps).
//
// With a declared LSB, a step far coarser than it is a firmware fault (the seed's float→int
// cast gave 1 °/s). Undeclared, the lattice itself is judged by what it does to the mean:
// noise of σ dithers a lattice of step q, and the mean of rounded Gaussian data is off by at
// most (q/π)·exp(−2π²σ²/q²) (the first term of Widrow's series), with σ the smallest noise
// the readings allow (their std less q/2). The check fails when that bound exceeds the mean's
// own standard error: an ITG-3200's 0.07 °/s LSB under 0.2 °/s of noise passes by many orders
// of magnitude, the seed's whole degrees do not.
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

#include "core/base/check.hpp"
#include "core/model/plan.hpp"

namespace gyrocal {

// The bound on the mean's error that a lattice of step `q_dps` leaves under Gaussian noise of
// `sigma_dps` (rounding; truncation adds up to q/2 that no noise removes).
double lattice_bias_bound_dps(double q_dps, double sigma_dps);

class ResolutionCheck {
 public:
  void add(const Eigen::Vector3d& gyro_dps);
  // Per axis: the lattice step in °/s, or 0 when the values are not on a lattice.
  Eigen::Vector3d step_dps() const;
  // Per axis: every reading so far was the same value (a stuck axis, or a lattice so coarse
  // that the noise never crosses a step).
  std::array<bool, 3> constant() const;
  // `std_dps` and `sem_dps` are the capture's so far (CaptureSummary).
  CheckResult result(const CheckThresholds& thresholds, const Eigen::Vector3d& std_dps,
                     const Eigen::Vector3d& sem_dps) const;

 private:
  static constexpr size_t kKept = 4096;
  std::array<double, 3> min_step_{0, 0, 0};
  std::array<std::vector<double>, 3> first_;
  Eigen::Vector3d last_ = Eigen::Vector3d::Zero();
  int64_t n_ = 0;
};

}  // namespace gyrocal
