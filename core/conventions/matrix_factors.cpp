#include "core/conventions/matrix_factors.hpp"

#include <Eigen/QR>

namespace gyrocal {

LowerTimesRotation lower_times_rotation(const Eigen::Matrix3d& m) {
  // Mᵀ = Q·U (QR, U upper triangular), so M = Uᵀ·Qᵀ: L = Uᵀ, R = Qᵀ; the signs then moved so
  // that L's diagonal is positive (D·D = I between the two).
  const Eigen::HouseholderQR<Eigen::Matrix3d> qr(m.transpose());
  const Eigen::Matrix3d q = qr.householderQ();
  const Eigen::Matrix3d u = qr.matrixQR().triangularView<Eigen::Upper>();
  Eigen::Matrix3d lower = u.transpose(), rotation = q.transpose();
  for (int i = 0; i < 3; ++i) {
    if (lower(i, i) < 0) {
      lower.col(i) *= -1;
      rotation.row(i) *= -1;
    }
  }
  return {lower, rotation};
}

GainsTimesUnitRows gains_times_unit_rows(const Eigen::Matrix3d& m) {
  GainsTimesUnitRows out;
  for (int i = 0; i < 3; ++i) {
    out.gains[i] = m.row(i).norm();
    out.unit_rows.row(i) = m.row(i) / out.gains[i];
  }
  return out;
}

}  // namespace gyrocal
