// A recording of the whole bench cut into short windows, each said to be the cube still (the
// platter stopped), the platter turning steadily, or neither (the hand, a spin-up): what
// finding the plan's steps in one recording (step_finder.hpp) starts from. Judged against the
// recording's own noise and the plan's rates, never by an absolute gyro rate: the gyro's bias
// (tens of °/s on a consumer part) is measured here first, from the windows where the cube is
// still at every placement.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <span>
#include <vector>

#include "core/base/sample.hpp"
#include "core/model/plan.hpp"

namespace gyrocal {

enum class Motion { kStill, kTurning, kMoving };

struct MotionWindow {
  size_t first = 0, end = 0;  // its samples [first, end)
  double t0_s = 0, t1_s = 0;  // its first and last sample's time
  Eigen::Vector3d gyro_mean_dps = Eigen::Vector3d::Zero();
  double gyro_scatter_dps = 0;  // the norm of the axes' standard deviations
  std::optional<Eigen::Vector3d> accel_mean_g;
  double accel_scatter_g = 0;
  Motion motion = Motion::kMoving;
  Eigen::Vector3d rate_dps = Eigen::Vector3d::Zero();  // the gyro less its bias
};

struct MotionWindows {
  std::vector<MotionWindow> windows;
  Eigen::Vector3d bias_dps = Eigen::Vector3d::Zero();  // the gyro's, from the still windows
  bool bias_measured = false;  // false: no still window (the bias is taken as 0)
  double window_s = 0;
};

// The windows of a recording (samples in time order) for this plan: a quarter of a second, or
// ten samples of a slow one; a gap in the time stamps ends a window.
MotionWindows motion_windows(std::span<const Sample> samples, const Plan& plan,
                             const Channels& channels);

// The rates the plan's rotating steps turn at, °/s, each once.
std::vector<double> plan_rates_dps(const Plan& plan);

}  // namespace gyrocal
