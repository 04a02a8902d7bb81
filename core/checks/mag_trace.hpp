// A rotating step's magnetometer readings for the hard- and soft-iron fit (core/fit/mag_fit):
// every stride-th reading, the stride doubling whenever kCapacity are kept, so a step of any
// length keeps between kCapacity/2 and kCapacity of them, evenly spread over it. Fed every
// counted sample, bounded memory.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace gyrocal {

class MagTrace {
 public:
  static constexpr size_t kCapacity = 512;

  void add(const Eigen::Vector3d& mag) {
    if (seen_++ % stride_ != 0) return;
    readings_.push_back(mag);
    if (readings_.size() < kCapacity) return;
    for (size_t i = 0; 2 * i < readings_.size(); ++i) readings_[i] = readings_[2 * i];
    readings_.resize((readings_.size() + 1) / 2);
    stride_ *= 2;
  }
  const std::vector<Eigen::Vector3d>& readings() const { return readings_; }

 private:
  std::vector<Eigen::Vector3d> readings_;
  int64_t stride_ = 1, seen_ = 0;
};

}  // namespace gyrocal
