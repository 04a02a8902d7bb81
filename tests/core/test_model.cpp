#include <gtest/gtest.h>

#include <Eigen/LU>

#include "core/model/model.hpp"

namespace gyrocal {
namespace {

CalibrationParams sample_params() {
  return {{0.99, 1.02, 0.97}, {0.011, -0.007, 0.004, 0.009, -0.012, 0.003}, {0.5, -0.25, 0.125}};
}

TEST(Model, MisalignmentMatrixPlacesAnglesAsTheSeed) {
  const Alpha a{1, 2, 3, 4, 5, 6};  // yz, zy, xz, zx, xy, yx
  Eigen::Matrix3d expected;
  expected << 1, -1, 2,  //
      3, 1, -4,          //
      -5, 6, 1;
  EXPECT_EQ(misalignment_matrix(a), expected);
}

TEST(Model, DecompositionInvertsTheSensitivityMatrixExactly) {
  const CalibrationParams p = sample_params();
  const CalibrationParams q = decompose_sensitivity(sensitivity_matrix(p), p.bias_dps);
  EXPECT_LT((q.to_vector() - p.to_vector()).cwiseAbs().maxCoeff(), 1e-14);
}

TEST(Model, CorrectionIsTheInverseOfSensitivity) {
  const CalibrationParams p = sample_params();
  EXPECT_LT((correction_matrix(p) * sensitivity_matrix(p) - Eigen::Matrix3d::Identity()).norm(),
            1e-14);
  const Eigen::Vector3d w(-120.5, 33.0, 160.25);
  EXPECT_LT((calibrate(p, apply_model(p, w)) - w).norm(), 1e-12);
}

TEST(Model, ParameterVectorRoundTrips) {
  const CalibrationParams p = sample_params();
  EXPECT_EQ(CalibrationParams::from_vector(p.to_vector()).to_vector(), p.to_vector());
  EXPECT_EQ(p.to_vector()[3], p.alpha_rad.yz);
  EXPECT_EQ(p.to_vector()[8], p.alpha_rad.yx);
  EXPECT_EQ(p.to_vector()[11], p.bias_dps.z());
}

TEST(Model, IdentityHasUnitGainsAndNoBias) {
  EXPECT_EQ(sensitivity_matrix(CalibrationParams::identity()), Eigen::Matrix3d::Identity());
}

}  // namespace
}  // namespace gyrocal
