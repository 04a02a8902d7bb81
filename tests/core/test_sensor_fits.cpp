// The accelerometer's and the magnetometer's calibrations as a session judges them: the
// magnetometer's noise estimated from its residuals with intervals that still cover the truth
// 95 ± 2 % of the time, a step in another field naming itself in the verdict, the seed's
// one-hemisphere poses condemned for their biases' precision and the default plan's flipped
// cube trusted, and a session without the channel saying so.
#include "core/fit/sensor_fits.hpp"

#include <gtest/gtest.h>

#include <random>

#include "core/model/geometry.hpp"
#include "tests/support/mag_circles.hpp"
#include "tests/support/smoke_set.hpp"

namespace gyrocal {
namespace {

SensorInputs with_circles(std::vector<MagCircle> circles) {
  SensorInputs in;
  in.has_mag = true;
  in.mag_noise_known = false;
  for (MagCircle& c : circles) c.noise = Eigen::Vector3d::Ones();  // not known: a placeholder
  in.circles = std::move(circles);
  return in;
}

TEST(SensorFits, TheMagnetometersEstimatedNoiseKeepsItsIntervalsHonest) {
  std::mt19937_64 rng(77);
  const MagCalibration t = testing::mag_truth();
  const Plan plan = default_plan();
  constexpr int kRuns = testing::runs_for_build(400, 100);
  constexpr double kNoise = 0.3;
  std::array<int, 3> covered{}, counted{};
  double noise_ratio_sum = 0;
  int dof = 0;
  auto count = [&](size_t group, double value, double truth_value, double std) {
    ++counted[group];
    covered[group] += std::abs(value - truth_value) <= 1.96 * std;
  };
  for (int r = 0; r < kRuns; ++r) {
    const MagResult m =
        calibrate_magnetometer(with_circles(testing::observe_circles(t, rng, kNoise)), plan);
    ASSERT_TRUE(m.fit) << m.not_fitted;
    ASSERT_TRUE(m.noise_estimated);
    EXPECT_FALSE(m.fit->p_value);
    const MagFit& f = *m.fit;
    noise_ratio_sum += m.noise / kNoise;
    dof = f.dof;
    for (int k = 0; k < 3; ++k)
      count(0, f.calibration.hard_iron[k], t.hard_iron[k], f.hard_iron_std[k]);
    count(1, f.calibration.field_norm, t.field_norm, f.field_norm_std);
    for (int a = 0; a < 3; ++a)
      for (int b = a; b < 3; ++b)
        count(2, f.calibration.soft_iron(a, b), t.soft_iron(a, b), f.soft_iron_std(a, b));
    EXPECT_TRUE(m.verdict.trustworthy) << (m.verdict.reasons.empty() ? "" : m.verdict.reasons[0]);
  }
  const char* groups[] = {"hard iron", "field", "soft iron"};
  for (size_t g = 0; g < 3; ++g)
    EXPECT_NEAR(static_cast<double>(covered[g]) / counted[g], 0.95,
                testing::tolerance_at(0.02, 400, kRuns))
        << groups[g];
  // σ̂ on dof residuals has a relative standard error of 1/√(2·dof): its mean over the runs is
  // the noise within four of that over √runs.
  EXPECT_NEAR(noise_ratio_sum / kRuns, 1.0, 4 / std::sqrt(2.0 * dof * kRuns));
}

TEST(SensorFits, AStepInTheMotorsFieldIsNamedInTheMagnetometersVerdict) {
  std::mt19937_64 rng(5);
  const MagResult m = calibrate_magnetometer(
      with_circles(testing::observe_circles(testing::mag_truth(), rng, 0.3, 120, 4, 1.03)),
      default_plan());
  ASSERT_TRUE(m.fit);
  EXPECT_FALSE(m.verdict.trustworthy);
  ASSERT_FALSE(m.verdict.reasons.empty());
  const std::string id = seed_plan().steps[4].id;
  bool named = false;
  for (const std::string& r : m.verdict.reasons) named |= r.find(id) != std::string::npos;
  EXPECT_TRUE(named) << m.verdict.reasons[0];
}

// The poses of a plan's steps: gravity along each up axis through a truth, `sem_g` per axis.
SensorInputs poses_of(const Plan& plan, double sem_g, std::mt19937_64& rng) {
  AccelParams truth;
  truth.gain = {1.004, 0.997, 1.006};
  truth.alpha_yz_rad = 0.002, truth.alpha_zy_rad = -0.0015, truth.alpha_zx_rad = 0.003;
  truth.bias_g = {0.008, -0.006, 0.012};
  std::normal_distribution<double> normal;
  SensorInputs in;
  in.has_accel = true;
  for (const Step& s : plan.steps)
    in.poses.push_back({s.id,
                        accel_reading(truth, up_axis(s)) +
                            sem_g * Eigen::Vector3d(normal(rng), normal(rng), normal(rng)),
                        Eigen::Vector3d::Constant(sem_g), std::nullopt});
  return in;
}

TEST(SensorFits, TheSeedsHemisphereCannotDetermineTheAccelerometersBiasesTheDefaultPlanCan) {
  std::mt19937_64 rng(9);
  constexpr double kSemG = 2e-4;  // 3 mg of noise over a 3 s window at 50 Hz
  Plan seed = seed_plan();
  seed.steps.push_back(default_plan().steps.at(9));  // the still step, x up
  const AccelResult weak = calibrate_accelerometer(poses_of(seed, kSemG, rng), seed);
  ASSERT_TRUE(weak.fit) << weak.not_fitted;
  EXPECT_FALSE(weak.verdict.trustworthy);
  bool biases = false;
  for (const std::string& r : weak.verdict.reasons) biases |= r.find("biases") != std::string::npos;
  EXPECT_TRUE(biases);

  const Plan plan = default_plan();
  const AccelResult good = calibrate_accelerometer(poses_of(plan, kSemG, rng), plan);
  ASSERT_TRUE(good.fit) << good.not_fitted;
  EXPECT_TRUE(good.verdict.trustworthy)
      << (good.verdict.reasons.empty() ? "" : good.verdict.reasons[0]);
  EXPECT_LT(good.fit->std_error.segment<3>(6).maxCoeff(), plan.fit.max_accel_bias_std_g);
}

// The bias against temperature where the windows span the plan's temp_range_c and the poses
// tell its slope (the default plan's poses captured twice, 4 °C apart). One warm-up through the
// plan ties the slope to the poses' directions: still modelled, and the verdict asks for the
// poses again. A constant bias, and a note that says why, where they span less or there are
// under twelve poses (then the verdict says so too).
TEST(SensorFits, TheAccelerometersTemperatureModelIsFittedWhereThePosesTellTheSlope) {
  std::mt19937_64 rng(10);
  const Plan plan = default_plan();
  auto warming = [](SensorInputs in, double step_c) {
    for (size_t i = 0; i < in.poses.size(); ++i)
      in.poses[i].temp_c = 24 + step_c * static_cast<double>(i);
    return in;
  };
  Plan twice = plan;
  for (Step step : plan.steps) {
    step.id += "-warm";
    twice.steps.push_back(step);
  }
  SensorInputs two_temperatures = poses_of(twice, 2e-4, rng);
  for (size_t i = 0; i < two_temperatures.poses.size(); ++i)
    two_temperatures.poses[i].temp_c = i < plan.steps.size() ? 24.0 : 28.0;
  const AccelResult spanned = calibrate_accelerometer(two_temperatures, twice);
  ASSERT_TRUE(spanned.fit) << spanned.not_fitted;
  ASSERT_TRUE(spanned.fit->temperature) << spanned.temperature_note;
  EXPECT_TRUE(spanned.temperature_spanned);
  EXPECT_TRUE(spanned.temperature_note.empty());
  EXPECT_TRUE(spanned.verdict.trustworthy)
      << (spanned.verdict.reasons.empty() ? "" : spanned.verdict.reasons[0]);
  EXPECT_NEAR(spanned.fit->temperature->reference_c, 26, 1e-9);
  EXPECT_EQ(spanned.fit->dof, static_cast<int>(twice.steps.size()) - 12);

  const AccelResult ramp = calibrate_accelerometer(warming(poses_of(plan, 2e-4, rng), 0.3), plan);
  ASSERT_TRUE(ramp.fit);
  EXPECT_TRUE(ramp.fit->temperature);
  EXPECT_FALSE(ramp.verdict.trustworthy);
  ASSERT_FALSE(ramp.verdict.reasons.empty());
  EXPECT_NE(ramp.verdict.reasons.back().find("capture the same poses again at another temperature"),
            std::string::npos)
      << ramp.verdict.reasons.back();

  const AccelResult narrow =
      calibrate_accelerometer(warming(poses_of(plan, 2e-4, rng), 0.05), plan);
  ASSERT_TRUE(narrow.fit);
  EXPECT_FALSE(narrow.fit->temperature);
  EXPECT_EQ(narrow.temperature_note.rfind("not modelled: the static windows span 0.60 degC", 0), 0u)
      << narrow.temperature_note;

  Plan seed = seed_plan();
  seed.steps.push_back(default_plan().steps.at(9));
  const AccelResult few = calibrate_accelerometer(warming(poses_of(seed, 2e-4, rng), 0.5), seed);
  ASSERT_TRUE(few.fit) << few.not_fitted;
  EXPECT_FALSE(few.fit->temperature);
  EXPECT_TRUE(few.temperature_spanned);
  EXPECT_NE(few.temperature_note.find("twelve"), std::string::npos) << few.temperature_note;
  EXPECT_NE(few.temperature_note.find("fitted as a constant"), std::string::npos);
  EXPECT_EQ(few.verdict.reasons.back(), "its bias against temperature: " + few.temperature_note);

  const AccelResult untimed = calibrate_accelerometer(poses_of(plan, 2e-4, rng), plan);
  EXPECT_EQ(untimed.temperature_note, "not modelled: the static windows have no temperature");
}

// One warm-up through the default plan, 0.3 °C a pose, an accelerometer whose bias drifts
// 0.2 mg/°C: the slope is kept, and over 400 sessions every group's 95 % intervals hold the
// truth 95 ± 2.5 % of the time (its bias at T0) — left out, the gains' would hold it 72 %.
TEST(SensorFits, TheKeptTemperatureSlopeKeepsTheAccelerometersIntervalsHonest) {
  std::mt19937_64 rng(11);
  const Plan plan = default_plan();
  const Eigen::Vector3d slope(2e-4, -1.6e-4, 2.4e-4);
  const AccelVector truth = [] {
    AccelParams p;
    p.gain = {1.004, 0.997, 1.006};
    p.alpha_yz_rad = 0.002, p.alpha_zy_rad = -0.0015, p.alpha_zx_rad = 0.003;
    p.bias_g = {0.008, -0.006, 0.012};
    return p.to_vector();
  }();
  std::array<int, 3> covered{}, counted{};
  constexpr int kRuns = testing::runs_for_build(400, 100);
  for (int run = 0; run < kRuns; ++run) {
    SensorInputs in = poses_of(plan, 2e-4, rng);
    for (size_t i = 0; i < in.poses.size(); ++i) {
      in.poses[i].temp_c = 24 + 0.3 * static_cast<double>(i);
      in.poses[i].mean_g += slope * (*in.poses[i].temp_c - 24);
    }
    const AccelResult r = calibrate_accelerometer(in, plan);
    ASSERT_TRUE(r.fit && r.fit->temperature) << r.not_fitted << r.temperature_note;
    AccelVector want = truth;
    want.segment<3>(6) += slope * (r.fit->temperature->reference_c - 24);
    const AccelVector theta = r.fit->params.to_vector();
    for (int k = 0; k < kAccelParamCount; ++k) {
      ++counted[static_cast<size_t>(k / 3)];
      covered[static_cast<size_t>(k / 3)] +=
          std::abs(theta[k] - want[k]) <= 1.96 * r.fit->std_error[k];
    }
  }
  for (size_t g = 0; g < 3; ++g)
    EXPECT_NEAR(static_cast<double>(covered[g]) / counted[g], 0.95,
                testing::tolerance_at(0.025, 400, kRuns))
        << g;
}

TEST(SensorFits, ASessionWithoutTheChannelSaysSo) {
  const Plan plan = default_plan();
  const SensorInputs none;
  EXPECT_NE(calibrate_accelerometer(none, plan).not_fitted.find("no accelerometer"),
            std::string::npos);
  EXPECT_NE(calibrate_magnetometer(none, plan).not_fitted.find("no magnetometer"),
            std::string::npos);
  SensorInputs few;
  few.has_accel = true;
  const AccelResult r = calibrate_accelerometer(few, plan);
  EXPECT_FALSE(r.fit);
  EXPECT_NE(r.not_fitted.find("nine"), std::string::npos) << r.not_fitted;
}

}  // namespace
}  // namespace gyrocal
