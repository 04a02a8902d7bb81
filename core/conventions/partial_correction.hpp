// What a target's convention leaves of a reading's error when it holds only part of gyrocal's
// correction: the target computes `applied`·(reading − bias) where gyrocal computes C·(reading −
// bias), C = M⁻¹. With reading − bias = M·truth, the target's estimate is applied·M·truth, and
// its worst relative error over every direction of the truth is the largest singular value of
// applied·M − I (PX4's gyro: applied = I, the gains and misalignment dropped).
#pragma once

#include <Eigen/Core>

namespace gyrocal {

// max over unit x of |(applied·M − I)·x|: a fraction of the reading's magnitude.
double worst_relative_error(const Eigen::Matrix3d& applied, const Eigen::Matrix3d& sensitivity);

}  // namespace gyrocal
