// The effective resolution of the data: the lattice its values lie on, against the declared
// LSB. The step is the smallest non-zero difference between consecutive readings, confirmed
// on the capture's first 4096 readings (every difference a whole number of steps). A step far
// coarser than the LSB is a firmware fault (the seed's float→int cast gave 1 °/s), and the
// mean of truncated data can be off by up to half a step.
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

#include "core/check.hpp"
#include "core/plan.hpp"

namespace gyrocal {

class ResolutionCheck {
 public:
  void add(const Eigen::Vector3d& gyro_dps);
  // Per axis: the lattice step in °/s, or 0 when the values are not on a lattice.
  Eigen::Vector3d step_dps() const;
  CheckResult result(const CheckThresholds& thresholds) const;

 private:
  static constexpr size_t kKept = 4096;
  std::array<double, 3> min_step_{0, 0, 0};
  std::array<std::vector<double>, 3> first_;
  Eigen::Vector3d last_ = Eigen::Vector3d::Zero();
  int64_t n_ = 0;
};

}  // namespace gyrocal
