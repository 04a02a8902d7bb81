// The magnetometer's hard and soft iron from the circles the rotating steps trace, against
// generated readings of a known truth: the truth within the reported errors (Monte Carlo
// coverage per group), χ²'s p-values uniform, a step with another field named, bad input refused.
#include "core/fit/mag_fit.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>

#include <numbers>
#include <random>

#include "core/model/axis.hpp"
#include "core/model/geometry.hpp"
#include "core/model/plan.hpp"
#include "tests/support/mag_circles.hpp"
#include "tests/support/monte_carlo.hpp"
#include "tests/support/smoke_set.hpp"

namespace gyrocal {
namespace {

using testing::mag_truth;
using testing::observe_circles;

TEST(MagFit, ReadingAndCalibrationAreInverse) {
  const MagCalibration c = mag_truth();
  const Eigen::Vector3d field(20, -30, 31);
  EXPECT_LT((mag_calibrated(c, mag_reading(c, field)) - field).norm(), 1e-12);
  EXPECT_NEAR(c.soft_iron.determinant(), 1.0, 1e-12);
}

// 400 fits of the seed's nine circles at 0.3 µT: the 95 % intervals of the hard iron, the
// field and the soft iron hold the truth 95 ± 2 % of the time, and the p-values are uniform.
TEST(MagFit, IntervalsCoverTheTruthAndPValuesAreUniform) {
  std::mt19937_64 rng(31);
  const MagCalibration t = mag_truth();
  constexpr int kRuns = testing::runs_for_build(400, 100);
  std::array<int, 3> covered{}, counted{};
  std::vector<double> p_values;
  auto count = [&](size_t group, double value, double truth_value, double std) {
    ++counted[group];
    covered[group] += std::abs(value - truth_value) <= 1.96 * std;
  };
  for (int r = 0; r < kRuns; ++r) {
    auto fit = fit_magnetometer(observe_circles(t, rng, 0.3));
    ASSERT_TRUE(fit.ok()) << fit.error().message;
    ASSERT_TRUE(fit->p_value);
    p_values.push_back(*fit->p_value);
    for (int k = 0; k < 3; ++k)
      count(0, fit->calibration.hard_iron[k], t.hard_iron[k], fit->hard_iron_std[k]);
    count(1, fit->calibration.field_norm, t.field_norm, fit->field_norm_std);
    for (int a = 0; a < 3; ++a)
      for (int b = a; b < 3; ++b)
        count(2, fit->calibration.soft_iron(a, b), t.soft_iron(a, b), fit->soft_iron_std(a, b));
    for (const MagCircleResidual& c : fit->circles) EXPECT_FALSE(c.off_ellipsoid) << c.id;
  }
  const char* groups[] = {"hard iron", "field", "soft iron"};
  for (size_t g = 0; g < 3; ++g)
    EXPECT_NEAR(static_cast<double>(covered[g]) / counted[g], 0.95,
                testing::tolerance_at(0.02, 400, kRuns))
        << groups[g];
  EXPECT_LT(testing::ks_uniform_distance(p_values), testing::ks_critical_1pct(p_values.size()));
}

// Least squares on circles that cover one side of the ellipsoid is biased by the noise's
// variance over the field: at 3 000 readings a step and 1.4 µT of noise, by about eight
// standard errors of h and B. The corrected score takes it out, its noise told only in shape
// as a session tells it: over 40 fits the mean of each z = (estimate − truth)/standard error
// is zero within three of its sampling errors (1/√40).
TEST(MagFit, ThousandsOfReadingsAStepLeaveTheEstimateUnbiased) {
  std::mt19937_64 rng(12);
  const MagCalibration t = mag_truth();
  constexpr int kRuns = testing::runs_for_build(40, 10);
  Eigen::Vector4d mean_z = Eigen::Vector4d::Zero();
  for (int r = 0; r < kRuns; ++r) {
    std::vector<MagCircle> circles = observe_circles(t, rng, 1.4, 3000);
    for (MagCircle& c : circles) c.noise = Eigen::Vector3d::Ones();  // a session's: its shape
    auto fit = fit_magnetometer(circles);
    ASSERT_TRUE(fit.ok()) << fit.error().message;
    const double scale = std::sqrt(fit->chi2 / fit->dof);  // the noise as the residuals tell it
    for (int k = 0; k < 3; ++k)
      mean_z[k] += (fit->calibration.hard_iron[k] - t.hard_iron[k]) /
                   (scale * fit->hard_iron_std[k] * kRuns);
    mean_z[3] +=
        (fit->calibration.field_norm - t.field_norm) / (scale * fit->field_norm_std * kRuns);
  }
  for (int k = 0; k < 4; ++k)
    EXPECT_NEAR(mean_z[k], 0, 3 / std::sqrt(kRuns)) << "hx hy hz B"[3 * k];
}

// The turntable's motor is a magnet: where the cube sits closer to it the field is stronger,
// and that step's circle lies off the ellipsoid of the others.
TEST(MagFit, AStepInAnotherFieldIsNamed) {
  std::mt19937_64 rng(4);
  auto fit = fit_magnetometer(observe_circles(mag_truth(), rng, 0.3, 120, 4, 1.03));
  ASSERT_TRUE(fit.ok());
  EXPECT_LT(*fit->p_value, 1e-6);
  int named = 0;
  for (const MagCircleResidual& c : fit->circles) named += c.off_ellipsoid;
  EXPECT_TRUE(fit->circles[4].off_ellipsoid);
  EXPECT_LE(named, 3);
}

// The motor's rotor is a magnet turning at its own speed: at one step a field of twice the noise
// turns three times faster than the platter, and its readings scatter about the ellipsoid more
// than they do with the platter stopped. That step is named; the others, their scatter their
// noise's, are not, and nor is a step whose stopped noise was not measured.
TEST(MagFit, AStepWhoseFieldIsNotACircleWithinItsNoiseIsNamed) {
  std::mt19937_64 rng(5);
  auto circles = observe_circles(mag_truth(), rng, 0.3);
  for (auto& c : circles) c.still_noise = 0.3;
  MagCircle& turning = circles[2];
  for (size_t k = 0; k < turning.readings.size(); ++k) {
    const double phi = 3 * 2 * std::numbers::pi * static_cast<double>(k) /
                       static_cast<double>(turning.readings.size());
    turning.readings[k] += 0.6 * Eigen::Vector3d(std::cos(phi), std::sin(phi), 0);
  }
  circles[5].still_noise.reset();
  auto fit = fit_magnetometer(circles);
  ASSERT_TRUE(fit.ok());
  for (size_t i = 0; i < circles.size(); ++i) {
    EXPECT_EQ(fit->circles[i].not_a_circle, i == 2) << circles[i].id;
    EXPECT_EQ(fit->circles[i].still_noise.has_value(), i != 5);
  }
}

TEST(MagFit, RefusesTooFewReadingsBadFiguresAndOnePlane) {
  std::mt19937_64 rng(2);
  auto circles = observe_circles(mag_truth(), rng, 0.3);
  EXPECT_FALSE(fit_magnetometer({circles[0]}).ok());
  auto bad = circles;
  bad[1].noise.y() = 0;
  auto zero = fit_magnetometer(bad);
  ASSERT_FALSE(zero.ok());
  EXPECT_NE(zero.error().message.find(circles[1].id), std::string::npos);
  bad = circles;
  bad[2].readings[5].x() = std::nan("");
  EXPECT_FALSE(fit_magnetometer(bad).ok());
  std::vector<MagCircle> flat = {circles[0], circles[0]};
  flat[1].id = "again";
  auto plane = fit_magnetometer(flat);
  ASSERT_FALSE(plane.ok());
  EXPECT_EQ(plane.error().code, ErrorCode::kUnidentified);
}

}  // namespace
}  // namespace gyrocal
