// The step error model against the process it describes: readings drawn as a step makes them
// (the cube tipped by a random placement error, the reference rate off by its own error, the
// capture's noise) through a sensitivity M, whose sample covariance must be Σ = known +
// λ·placement.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <cmath>

#include "core/base/random.hpp"
#include "core/base/units.hpp"
#include "core/fit/error_model.hpp"
#include "core/fit/tilt_draw.hpp"

namespace gyrocal {
namespace {

// Whitened by the predicted Σ, the readings' sample covariance is the identity to within the
// sampling error of n draws (≈ √(2/n) on the diagonal; the χ² shortening is heavier-tailed).
void expect_covariance_matches(const Eigen::Vector3d& up, double r, double rate_std,
                               const Eigen::Vector3d& sem, double placement_deg,
                               const Eigen::Matrix3d& m) {
  const double sigma_p = placement_deg * kRadPerDeg, lambda = sigma_p * sigma_p;
  const Eigen::Matrix3d sigma =
      step_error_covariance({up, r, rate_std, sem}, m, 0.0, lambda).at(lambda);
  const Eigen::Matrix3d l_inv =
      Eigen::LLT<Eigen::Matrix3d>(sigma).matrixL().solve(Eigen::Matrix3d::Identity());
  // Two directions across u: the placement error tips u by a normal angle along each.
  const Eigen::Vector3d e1 = up.unitOrthogonal(), e2 = up.cross(e1);
  Random rng(11);
  constexpr int kDraws = 200000;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d sum_sq = Eigen::Matrix3d::Zero();
  for (int i = 0; i < kDraws; ++i) {
    const Eigen::Vector3d tip = sigma_p * (rng.normal() * e1 + rng.normal() * e2);
    const double angle = tip.norm();
    const Eigen::Vector3d u_real =
        angle > 0 ? Eigen::AngleAxisd(angle, up.cross(tip).normalized()) * up : up;
    const double r_real = r + rate_std * rng.normal();
    Eigen::Vector3d y = m * (r_real * u_real);
    for (int a = 0; a < 3; ++a) y[a] += sem[a] * rng.normal();
    const Eigen::Vector3d w = l_inv * y;
    sum += w;
    sum_sq += w * w.transpose();
  }
  const Eigen::Vector3d mean = sum / kDraws;
  const Eigen::Matrix3d cov = sum_sq / kDraws - mean * mean.transpose();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      EXPECT_NEAR(cov(i, j), i == j ? 1.0 : 0.0, 0.02) << "Σ entry " << i << j << "\n" << cov;
}

TEST(StepErrorModel, TheCovarianceOfSimulatedReadingsIsSigma) {
  Eigen::Matrix3d m;
  m << 1.02, 0.004, -0.003, 0.002, 0.97, 0.006, -0.005, 0.001, 1.01;
  // A seed step (30° wedge) at 200 °/s with the placement error dominating across u.
  expect_covariance_matches(Eigen::Vector3d(0.5, 0, std::sqrt(0.75)), -200, 0.2,
                            Eigen::Vector3d(0.01, 0.012, 0.009), 0.3, m);
  // Flat and a crooked fixture: the along-u term (reference error, χ² shortening) matters too.
  expect_covariance_matches(Eigen::Vector3d::UnitY(), 200, 1.0, Eigen::Vector3d::Constant(0.05),
                            3.0, Eigen::Matrix3d::Identity());
}

TEST(StepErrorModel, AStaticStepIsItsCaptureNoiseAndTheFloor) {
  const StepErrorCovariance c =
      step_error_covariance({Eigen::Vector3d::UnitZ(), 0, 0, Eigen::Vector3d(0.01, 0, 0.02)},
                            Eigen::Matrix3d::Identity(), 0.005, 1e-4);
  EXPECT_TRUE(c.placement.isZero());
  EXPECT_TRUE(c.known.isApprox(Eigen::Vector3d(1e-4, 2.5e-5, 4e-4).asDiagonal().toDenseMatrix()));
}

}  // namespace
}  // namespace gyrocal

namespace gyrocal {
namespace {

// The p-value's tilt draws are the error model's placement and shortening: centred (the mean
// shortening is what the fit takes out), with covariance λ·placement + λ²·along·alongᵀ, the
// step's Σ less its capture noise and reference error.
TEST(TiltDraw, HasTheErrorModelsPlacementCovariance) {
  const Eigen::Vector3d up = Eigen::Vector3d(1, 0, 1).normalized();
  const double r = 200, lambda = std::pow(0.3 * kRadPerDeg, 2);
  Eigen::Matrix3d m;
  m << 0.99, 0.006, -0.012, 0.003, 0.967, 0.005, -0.008, 0.002, 0.987;
  const TiltShape tilt = tilt_shape(up, r, m);
  const StepErrorCovariance model = step_error_covariance({up, r, 0.0, {}}, m, 0.0, lambda);
  const Eigen::Matrix3d expected = model.at(lambda);
  EXPECT_LT((tilt.across * tilt.across.transpose() - model.placement).norm(),
            1e-9 * model.placement.norm());
  Random rng(3);
  constexpr int kDraws = 200000;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
  for (int i = 0; i < kDraws; ++i) {
    const Eigen::Vector3d e = tilt_error(tilt, lambda, {rng.normal(), rng.normal()});
    mean += e / kDraws;
    second += e * e.transpose() / kDraws;
  }
  const Eigen::Matrix3d cov = second - mean * mean.transpose();
  // Whitened by the model: the identity within the sampling error of 2·10⁵ draws.
  const Eigen::Matrix3d l_inv =
      Eigen::LLT<Eigen::Matrix3d>(expected).matrixL().solve(Eigen::Matrix3d::Identity());
  EXPECT_LT((l_inv * cov * l_inv.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(),
            0.02);
  EXPECT_LT((l_inv * mean).norm(), 0.01);
}

}  // namespace
}  // namespace gyrocal
