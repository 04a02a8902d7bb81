// The gyro's g-sensitivity from the static windows (core/fit/g_sensitivity.hpp): over many sets
// of the default plan's windows, the bias drifting through them, each G and bias interval covers
// its truth 95 % of the time and the test of G = 0 is uniform where G is 0; the seed's
// one-hemisphere poses determine G less well, and gravity in one plane not at all.
#include "core/fit/g_sensitivity.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/base/random.hpp"
#include "core/model/geometry.hpp"
#include "core/model/plan.hpp"
#include "tests/support/monte_carlo.hpp"

namespace gyrocal {
namespace {

// Each step's window, two minutes after the one before: the gyro at b + G·f plus a drift of
// 0.01 °/s an hour and noise, f the step's up (gravity's reaction).
std::vector<GyroAtRest> windows(const Plan& plan, const Eigen::Matrix3d& g, double noise_dps,
                                Random& rng) {
  const Eigen::Vector3d bias(0.023, -0.022, 0.054), drift_dps_per_h(0.01, -0.005, 0.02);
  std::vector<GyroAtRest> out;
  double t_s = 40;
  for (const Step& step : plan.steps) {
    const Eigen::Vector3d f = up_axis(step) * (1 + 0.003 * rng.normal());
    Eigen::Vector3d rate = bias + g * f + drift_dps_per_h * t_s / 3600;
    for (int i = 0; i < 3; ++i) rate[i] += noise_dps * rng.normal();
    out.push_back({step.id, rate, f, t_s});
    t_s += 120;
  }
  return out;
}

Eigen::Matrix3d truth() {
  Eigen::Matrix3d g;
  g << 0.02, -0.01, 0.005, 0.0, 0.03, -0.015, 0.01, 0.0, -0.02;
  return g;
}

TEST(GSensitivity, IntervalsCoverTheTruthAndTheZeroTestIsUniform) {
  Random rng(3);
  const Plan plan = default_plan();
  int inside = 0, total = 0, bias_inside = 0, bias_total = 0;
  std::vector<double> p_values;
  for (int trial = 0; trial < 600; ++trial) {
    auto fit = fit_g_sensitivity(windows(plan, truth(), 0.017, rng));
    ASSERT_TRUE(fit.ok()) << fit.error().message;
    EXPECT_EQ(fit->dof, static_cast<int>(plan.steps.size()) - 5);
    EXPECT_TRUE(fit->drift_fitted);
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j, ++total)
        inside +=
            std::abs(fit->g_dps_per_g(i, j) - truth()(i, j)) <= fit->t95 * fit->std_dps_per_g(i, j);
      bias_inside += std::abs(fit->bias_dps[i] - std::vector{0.023, -0.022, 0.054}[i]) <=
                     fit->t95 * fit->bias_std_dps[i];
      ++bias_total;
    }
    auto zero = fit_g_sensitivity(windows(plan, Eigen::Matrix3d::Zero(), 0.017, rng));
    ASSERT_TRUE(zero.ok());
    for (int i = 0; i < 3; ++i) p_values.push_back(zero->p_value_zero[i]);
  }
  const double coverage = static_cast<double>(inside) / total;
  EXPECT_NEAR(coverage, 0.95, 0.015);
  EXPECT_NEAR(static_cast<double>(bias_inside) / bias_total, 0.95, 0.02);
  EXPECT_LT(testing::ks_uniform_distance(p_values), testing::ks_critical_1pct(p_values.size()));
  // And a G of 0.03 °/s/g against 0.017 °/s of window noise is seen.
  auto seen = fit_g_sensitivity(windows(plan, 1.5 * truth(), 0.005, rng));
  ASSERT_TRUE(seen.ok());
  EXPECT_LT(seen->p_value_zero.maxCoeff(), 1e-3);
}

TEST(GSensitivity, TheSeedsOneHemisphereDeterminesItWorseAndOnePlaneNotAtAll) {
  Random rng(4);
  auto flipped = fit_g_sensitivity(windows(default_plan(), truth(), 0.017, rng));
  auto seed = fit_g_sensitivity(windows(seed_plan(), truth(), 0.017, rng));
  ASSERT_TRUE(flipped.ok());
  ASSERT_TRUE(seed.ok()) << seed.error().message;
  EXPECT_GT(seed->std_dps_per_g.maxCoeff(), 2 * flipped->std_dps_per_g.maxCoeff());
  std::vector<GyroAtRest> plane;
  for (int k = 0; k < 8; ++k) {
    const double a = 0.7 * k;
    plane.push_back({std::string(1, static_cast<char>('a' + k)), Eigen::Vector3d(0.02, 0, 0),
                     Eigen::Vector3d(std::cos(a), std::sin(a), 0)});
  }
  auto refused = fit_g_sensitivity(plane);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message.find("lies in a plane"), std::string::npos);
  EXPECT_FALSE(fit_g_sensitivity(std::vector<GyroAtRest>(plane.begin(), plane.begin() + 5)).ok());
}

}  // namespace
}  // namespace gyrocal
