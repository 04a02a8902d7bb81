// `export --format openvins`: the kalibr_imu_chain.yaml OpenVINS reads (its config folders'
// layout: `%YAML:1.0`, one `imu0` with the noise figures and the IMU intrinsics), for its
// "kalibr" model (docs/export.md). OpenVINS models a reading as
//   w_m = Tw·R_IMUtoGYRO·w + Tg·a + b_g,   a_m = Ta·R_IMUtoACC·a + b_a
// with Tw and Ta lower triangular (its kalibr model keeps only their lower triangles), and
// corrects it as w = R_GYROtoIMU·Tw⁻¹·(w_m − b_g − Tg·a). gyrocal's sensitivity M = Tw·R (its
// LQ factors); the IMU frame is the gyro's, the cube's axes as the fit fixed them.
#pragma once

#include "core/base/result.hpp"
#include "io/export/target_calibration.hpp"

namespace gyrocal {

// An error when the session has no noise figures (no still step with the accelerometer: the
// filter needs both sensors' noise).
Result<TargetFile> openvins_imu_chain(const TargetCalibration& c);

}  // namespace gyrocal
