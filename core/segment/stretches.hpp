// The stretches of a recording: its still and steadily turning windows (motion_windows.hpp)
// joined into runs, a brief interruption kept inside (a bump on the table, a touch on the
// platter: the step's checks judge it), the platter's spin-up and the hand between them left
// out. A turning stretch knows the still one just before it: its placement's static window.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "core/segment/motion_windows.hpp"

namespace gyrocal {

struct Stretch {
  Motion motion = Motion::kStill;  // kStill or kTurning
  size_t first = 0, end = 0;       // its samples [first, end)
  double t0_s = 0, t1_s = 0;
  // Turning: the rate's direction in the sensor frame, the bias out, and its size.
  Eigen::Vector3d rate_direction = Eigen::Vector3d::Zero();
  double rate_dps = 0;
  std::optional<Eigen::Vector3d> accel_mean_g;
  // Turning: the still stretch just before it, the platter stopped seconds before it started.
  std::optional<size_t> still_before;
  double seconds() const { return t1_s - t0_s; }
};

// `settle_max_s`: how long a spin-up may take between a static window and the turning.
std::vector<Stretch> stretches_of(const MotionWindows& windows, double settle_max_s);

}  // namespace gyrocal
