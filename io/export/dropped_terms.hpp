// What a target that holds less of a calibration than gyrocal leaves of a reading's error, as
// the sentence its file and `export` print (docs/export.md): the worst over every direction of
// the reading (core/conventions/partial_correction.hpp), at the plan's rate for the gyro and at
// 1 g for the accelerometer.
#pragma once

#include <Eigen/Core>
#include <string>

#include "io/export/target_calibration.hpp"

namespace gyrocal {

// The gyro corrected by its bias alone (PX4, ArduPilot): "PX4 has no gyro scale nor
// misalignment: dropping the gyro's gains and angles leaves up to 3.3 %: 6.6 °/s at 200 °/s".
std::string gyro_gains_dropped(const GyroForExport& gyro, const std::string& target);

// The accelerometer's scale applied per axis (`per_axis_scale`, 1/M_ii) with its misalignment
// dropped: "... leaves up to 4.1 mg at 1 g".
Eigen::Vector3d per_axis_scale(const Eigen::Matrix3d& sensitivity);
std::string accel_misalignment_dropped(const AccelForExport& accel, const std::string& target);

// A bound in a sentence: two significant digits, rounded up ("6.7", "0.014").
std::string bound_text(double x);

// The magnitude of a matrix acting on a unit vector at its worst (its largest singular value).
double worst_gain(const Eigen::Matrix3d& m);

// The g-sensitivity where a target does not hold it, or gyrocal does not apply it; the
// temperature slopes a target does not hold, over half the session's span.
std::string g_sensitivity_not_held(const GyroForExport& gyro, const std::string& target);
std::string gyro_slope_not_held(const GyroForExport& gyro, const std::string& target);
std::string accel_slope_not_held(const AccelForExport& accel, const std::string& target);

}  // namespace gyrocal
