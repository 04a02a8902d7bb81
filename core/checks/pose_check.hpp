// Is the cube placed as the step says? With an accelerometer, gravity's direction is the up
// axis in the sensor frame: which face is up, how far and toward which axis it is tilted, and
// its angle to the step's u. Without one, the raw rate's direction (before calibration, so
// with a wider tolerance) against ±u. An accelerometer read while turning (`accel_turning`: no
// static window) also feels the pull toward the axis, across it, which it cannot tell from a
// tilt: the rate's axis judges the pose then, and the reason says how far gravity read off it
// and how far off the axis that puts the cube.
#pragma once

#include <Eigen/Core>
#include <optional>

#include "core/base/check.hpp"
#include "core/model/plan.hpp"

namespace gyrocal {

// "z up, tilted 28.7° toward +y" for a unit up vector in the sensor frame.
std::string describe_pose(const Eigen::Vector3d& up);

CheckResult pose_check(const Plan& plan, const Step& step,
                       const std::optional<Eigen::Vector3d>& mean_accel_g,
                       const Eigen::Vector3d& mean_gyro_dps, bool accel_turning = false);

}  // namespace gyrocal
