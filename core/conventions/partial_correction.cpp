#include "core/conventions/partial_correction.hpp"

#include <Eigen/SVD>

namespace gyrocal {

double worst_relative_error(const Eigen::Matrix3d& applied, const Eigen::Matrix3d& sensitivity) {
  const Eigen::Matrix3d left = applied * sensitivity - Eigen::Matrix3d::Identity();
  return Eigen::JacobiSVD<Eigen::Matrix3d>(left).singularValues()[0];
}

}  // namespace gyrocal
