// The factorings of a sensitivity matrix other tools store (OpenVINS's triangular-times-
// rotation, imucal's gains-times-unit-rows) give the matrix back in their shapes, and the
// worst error of a partial correction is reached by some direction and exceeded by none.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <random>

#include "core/conventions/matrix_factors.hpp"
#include "core/conventions/partial_correction.hpp"

namespace gyrocal {
namespace {

using Eigen::Matrix3d;

Matrix3d near_identity(std::mt19937& rng, double spread) {
  std::uniform_real_distribution<double> u(-spread, spread);
  Matrix3d m = Matrix3d::Identity();
  for (int i = 0; i < 9; ++i) m(i / 3, i % 3) += u(rng);
  return m;
}

TEST(Conventions, LowerTimesRotationGivesTheMatrixBack) {
  std::mt19937 rng(1);
  for (int n = 0; n < 500; ++n) {
    const Matrix3d m = near_identity(rng, 0.3);
    if (m.determinant() <= 0) continue;
    const LowerTimesRotation f = lower_times_rotation(m);
    EXPECT_LT((f.lower * f.rotation - m).norm(), 1e-12);
    EXPECT_EQ(f.lower.triangularView<Eigen::StrictlyUpper>().toDenseMatrix().norm(), 0.0);
    for (int i = 0; i < 3; ++i) EXPECT_GT(f.lower(i, i), 0);
    EXPECT_LT((f.rotation * f.rotation.transpose() - Matrix3d::Identity()).norm(), 1e-12);
    EXPECT_NEAR(f.rotation.determinant(), 1, 1e-12);
  }
  // A lower triangular matrix is its own factor, with no rotation.
  Matrix3d l = Matrix3d::Identity();
  l(1, 0) = 0.01;
  l(2, 1) = -0.02;
  EXPECT_LT((lower_times_rotation(l).rotation - Matrix3d::Identity()).norm(), 1e-15);
}

TEST(Conventions, GainsTimesUnitRowsGivesTheMatrixBack) {
  std::mt19937 rng(2);
  for (int n = 0; n < 500; ++n) {
    const Matrix3d m = near_identity(rng, 0.2);
    const GainsTimesUnitRows f = gains_times_unit_rows(m);
    EXPECT_LT((f.gains.asDiagonal() * f.unit_rows - m).norm(), 1e-12);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(f.unit_rows.row(i).norm(), 1, 1e-14);
  }
}

TEST(Conventions, TheWorstRelativeErrorIsReachedAndNotExceeded) {
  std::mt19937 rng(3);
  std::normal_distribution<double> g(0, 1);
  for (int n = 0; n < 100; ++n) {
    const Matrix3d m = near_identity(rng, 0.05);
    const Matrix3d applied = m.diagonal().cwiseInverse().asDiagonal();
    const double worst = worst_relative_error(applied, m);
    double seen = 0;
    for (int k = 0; k < 2000; ++k) {
      const Eigen::Vector3d x = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
      const double e = (applied * m * x - x).norm();
      EXPECT_LE(e, worst * (1 + 1e-12));
      seen = std::max(seen, e);
    }
    EXPECT_GT(seen, 0.95 * worst);
  }
  EXPECT_NEAR(worst_relative_error(Matrix3d::Identity(), 1.02 * Matrix3d::Identity()), 0.02, 1e-15);
}

}  // namespace
}  // namespace gyrocal
