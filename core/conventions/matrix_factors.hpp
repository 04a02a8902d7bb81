// A 3×3 sensitivity matrix M (reading = M·truth + bias) factored the ways other tools store one.
#pragma once

#include <Eigen/Core>

namespace gyrocal {

// M = L·R: L lower triangular with a positive diagonal, R a proper rotation (det +1). OpenVINS's
// "kalibr" model writes a reading as T·R_IMUtoSENSOR·truth: T = L, R_IMUtoSENSOR = R. Unique
// for an invertible M with det M > 0 (an M with det < 0, a mirrored axis, has no such R: the
// caller refuses it).
struct LowerTimesRotation {
  Eigen::Matrix3d lower = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
};
LowerTimesRotation lower_times_rotation(const Eigen::Matrix3d& m);

// M = K·R: K diagonal (each row's length), R with rows of unit length, as imucal's Ferraris and
// turntable calibrations store theirs (K_a·R_a, K_g·R_g).
struct GainsTimesUnitRows {
  Eigen::Vector3d gains = Eigen::Vector3d::Ones();
  Eigen::Matrix3d unit_rows = Eigen::Matrix3d::Identity();
};
GainsTimesUnitRows gains_times_unit_rows(const Eigen::Matrix3d& m);

}  // namespace gyrocal
