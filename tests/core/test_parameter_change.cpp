// A device's calibrations compared: under no change, the comparison of all its parameters at
// once calls it moved in 5 % of comparisons (Monte Carlo), each z is standard normal, and a
// real change of a few standard errors is found.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "core/history/parameter_change.hpp"

namespace gyrocal {
namespace {

TEST(ParameterChange, ThresholdIsBonferronisOverTheParametersCompared) {
  EXPECT_NEAR(moved_threshold_z(1), 1.959964, 1e-5);   // 5 % two-sided
  EXPECT_NEAR(moved_threshold_z(31), 3.153563, 1e-5);  // 0.05/31 two-sided
  EXPECT_GT(moved_threshold_z(31), moved_threshold_z(12));
}

// 4000 pairs of calibrations of an unchanged device with 31 parameters (gyro, accelerometer and
// magnetometer), each parameter's error its own standard error: "moved" in 5 % of pairs at
// most, and not far below (Bonferroni is nearly exact for independent parameters: 4.9 %).
TEST(ParameterChange, AnUnchangedDeviceIsCalledMovedInFivePercentOfComparisons) {
  std::mt19937 rng(42);
  std::normal_distribution<double> n(0, 1);
  std::uniform_real_distribution<double> scale(0.001, 0.1);
  constexpr int kParameters = 31, kPairs = 4000;
  const double t = moved_threshold_z(kParameters);
  int moved = 0;
  double z_sum = 0, z2_sum = 0;
  for (int pair = 0; pair < kPairs; ++pair) {
    bool any = false;
    for (int p = 0; p < kParameters; ++p) {
      const double truth = 10 * n(rng), s1 = scale(rng), s2 = scale(rng);
      const ParameterChange c =
          parameter_change(truth + s1 * n(rng), s1, truth + s2 * n(rng), s2, t);
      any = any || c.moved;
      z_sum += c.z;
      z2_sum += c.z * c.z;
    }
    moved += any;
  }
  const double rate = static_cast<double>(moved) / kPairs;
  EXPECT_NEAR(rate, 0.049, 0.012);  // binomial σ at 4000 pairs: 0.0034
  const double count = kPairs * kParameters;
  EXPECT_NEAR(z_sum / count, 0, 0.02);
  EXPECT_NEAR(z2_sum / count, 1, 0.03);
}

TEST(ParameterChange, ARealChangeIsFound) {
  const double t = moved_threshold_z(12);
  const ParameterChange c = parameter_change(0.100, 0.006, 0.181, 0.0067, t);
  EXPECT_NEAR(c.delta, 0.081, 1e-12);
  EXPECT_NEAR(c.std, std::hypot(0.006, 0.0067), 1e-12);
  EXPECT_TRUE(c.moved);
  EXPECT_FALSE(parameter_change(0.100, 0.006, 0.110, 0.006, t).moved);
  // Exact values without errors: any change is a move, none is not.
  EXPECT_TRUE(parameter_change(1, 0, 1.5, 0, t).moved);
  EXPECT_FALSE(parameter_change(1, 0, 1, 0, t).moved);
}

}  // namespace
}  // namespace gyrocal
