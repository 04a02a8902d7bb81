#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "core/base/random.hpp"
#include "core/checks/capture_stats.hpp"
#include "core/checks/reference_rate.hpp"
#include "core/model/geometry.hpp"
#include "io/sources/sim_config.hpp"
#include "io/sources/sim_source.hpp"
#include "tests/support/test_support.hpp"

namespace gyrocal {
namespace {

std::vector<Sample> capture(SimSource& sim, const Plan& plan, const Step& step) {
  EXPECT_TRUE(sim.begin_step(plan, step).ok());
  std::vector<Sample> all, buffer(1000);
  for (;;) {
    auto n = sim.read(buffer, std::chrono::milliseconds(100));
    EXPECT_TRUE(n.ok());
    if (n->step_ended) break;
    all.insert(all.end(), buffer.begin(), buffer.begin() + static_cast<long>(n->samples));
  }
  return all;
}

SimConfig quiet() {
  SimConfig c;
  c.noise_dps_per_sqrt_hz = 0;
  c.lsb_dps = 0;
  c.bias_rw_dps_per_sqrt_s = 0;
  c.bias_tc_dps_per_c = Eigen::Vector3d::Zero();
  c.ripple_dps = 0;
  c.rpm_drift_pct_per_min = 0;
  c.placement_deg = 0;
  c.accel_noise_g = 0;
  c.mag_noise_ut = 0;
  return c;
}

// A rotating step: the platter stopped for the plan's static window and the operator's delay,
// spun up, then the step's 20 s of turning; the accelerometer reads gravity through its truth,
// and turning, the pull toward the axis too.
TEST(SimSource, FollowsThePlanStep) {
  const Plan plan = default_plan();
  SimConfig config = quiet();
  config.radius_m = 0.05;  // the cube 5 cm off the axis
  SimSource sim(config, "sim");
  const Step& step = *plan.find_step("x-z-30");
  const auto samples = capture(sim, plan, step);
  const double stopped_s = plan.turntable.static_window_s + config.start_delay_s;
  const double lead_s = stopped_s + config.spin_up_s;
  ASSERT_EQ(samples.size(), static_cast<size_t>(std::lround((lead_s + 20) * 50)));
  const auto stopped = static_cast<size_t>(stopped_s * 50);
  const auto turning = static_cast<size_t>(lead_s * 50);
  EXPECT_LT((samples[stopped - 1].gyro_dps - config.truth.bias_dps).norm(), 1e-9);
  EXPECT_GT(samples[turning].gyro_dps.norm(), 150);
  const double omega = -plan.turntable.rpm * 6 * 1.003;
  const Eigen::Vector3d expected = apply_model(config.truth, omega * up_axis(step));
  EXPECT_LT((samples[turning + 500].gyro_dps - expected).norm(), 1e-6);
  EXPECT_LT((samples[10].accel_g - accel_reading(config.accel_truth, up_axis(step))).norm(), 1e-12);
  // Turning, the pull toward the axis: ω²·r across up (0.062 g at 200.6 °/s and 5 cm).
  const Eigen::Vector3d force =
      accel_calibrated(config.accel_truth, samples[turning + 500].accel_g);
  const Eigen::Vector3d up = up_axis(step);
  const double pull_g = std::pow(omega * std::numbers::pi / 180, 2) * config.radius_m / 9.80665;
  EXPECT_NEAR(force.dot(up), 1, 1e-9);
  EXPECT_NEAR((force - force.dot(up) * up).norm(), pull_g, 1e-5);
  EXPECT_NEAR(pull_g, 0.0627, 5e-4);
  // Bench time: the first step (its lead and 20 s) and a setup's 60 s before this one.
  EXPECT_DOUBLE_EQ(samples[0].t_s, lead_s + 20 + 60);
  EXPECT_NEAR(samples.back().t_s - samples[0].t_s, static_cast<double>(samples.size() - 1) / 50,
              1e-9);
  // Without a static window in the plan the platter turns from the first sample.
  Plan turning_at_once = plan;
  turning_at_once.turntable.static_window_s = 0;
  const auto at_once = capture(sim, turning_at_once, *turning_at_once.find_step("x-z-30"));
  ASSERT_EQ(at_once.size(), 1000u);
  EXPECT_LT((at_once[500].gyro_dps - expected).norm(), 1e-6);
}

TEST(SimSource, IsDeterministicPerStepWhateverCameBefore) {
  const Plan plan = default_plan();
  SimSource a(SimConfig{}, "sim"), b(SimConfig{}, "sim");
  for (const Step& s : plan.steps) capture(a, plan, s);  // a has simulated every step first
  const auto again = capture(a, plan, plan.steps[4]);
  const auto fresh = capture(b, plan, plan.steps[4]);
  ASSERT_EQ(again.size(), fresh.size());
  for (size_t i = 0; i < again.size(); i += 50) EXPECT_EQ(again[i].gyro_dps, fresh[i].gyro_dps);
}

TEST(SimSource, MagnetometerShowsThePlatterRate) {
  const Plan plan = default_plan();
  SimSource sim(SimConfig{}, "sim");
  const Step& step = plan.steps[7];
  auto samples = capture(sim, plan, step);
  // The turning part, after the static window and the spin-up.
  const SimConfig c;
  samples.erase(samples.begin(), samples.begin() + std::lround((plan.turntable.static_window_s +
                                                                c.start_delay_s + c.spin_up_s) *
                                                               c.rate_hz));
  MagnetometerRateEstimator e(up_axis(step));
  for (const auto& s : samples) e.add(s.t_s, s.mag);
  const auto r = e.estimate();
  ASSERT_TRUE(r);
  double mean_rate = 0;
  const double sim_start =
      samples.front().t_s - (plan.turntable.static_window_s + c.start_delay_s + c.spin_up_s);
  for (const auto& s : samples)
    mean_rate += sim.platter_at(s.t_s - sim_start).rate_dps / static_cast<double>(samples.size());
  EXPECT_NEAR(r->rate_about_up_dps, mean_rate, 4 * r->std_dps + 0.01);
  EXPECT_LT(mean_rate, -200.0);  // cw, and 0.3 % fast
}

TEST(SimSource, QuantisesAndTruncates) {
  const Plan plan = default_plan();
  SimConfig c;
  SimSource lsb(c, "sim");
  for (const auto& s : capture(lsb, plan, plan.steps[0]))
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(std::remainder(s.gyro_dps[i] * 14.375, 1.0), 0, 1e-9);
  c.truncate_to_int = true;
  SimSource cast(c, "sim,truncate=1");
  for (const auto& s : capture(cast, plan, plan.steps[0]))
    for (int i = 0; i < 3; ++i) EXPECT_EQ(s.gyro_dps[i], std::trunc(s.gyro_dps[i]));
}

TEST(SimSource, StaticStepsDoNotTurn) {
  Plan plan = default_plan();
  plan.steps[0].role = StepRole::kStatic;
  SimSource sim(quiet(), "sim");
  const auto samples = capture(sim, plan, plan.steps[0]);
  EXPECT_LT((samples[100].gyro_dps - sim.config().truth.bias_dps).norm(), 1e-9);
  EXPECT_LT((samples[100].mag - samples[900].mag).norm(), 1e-9);
}

TEST(SimConfig, SpecKeysOverrideTheFile) {
  testing::TempDir dir;
  testing::write_text(
      dir / "bench.toml",
      "noise = 0.05\nkx = 1.01\nseed = 9\ntruncate = true\n[tilt]\n\"x-z-45\" = 40\n");
  auto spec = parse_source_spec("sim,config=" + dir / "bench.toml" + ",kx=1.02");
  ASSERT_TRUE(spec.ok());
  auto c = sim_config_from_spec(*spec);
  ASSERT_TRUE(c.ok()) << c.error().message;
  EXPECT_EQ(c->noise_dps_per_sqrt_hz, 0.05);
  EXPECT_EQ(c->truth.gain.x(), 1.02);
  EXPECT_EQ(c->seed, 9u);
  EXPECT_TRUE(c->truncate_to_int);
  EXPECT_EQ(c->tilt_fault_deg.at("x-z-45"), 40);
  testing::write_text(dir / "bad.toml", "noise = 0.05\nnoize = 1\n");
  auto bad = parse_source_spec("sim,config=" + dir / "bad.toml");
  auto e = sim_config_from_spec(*bad);
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.error().message.find("bad.toml:2: unknown sim option 'noize'"), std::string::npos)
      << e.error().message;
}

TEST(SimConfig, TheSeedIsAWholeNumberOf64Bits) {
  SimConfig c;
  ASSERT_TRUE(c.set("seed", "18446744073709551615").ok());
  EXPECT_EQ(c.seed, 18446744073709551615u);  // every digit kept, which a double would round
  ASSERT_TRUE(c.set("seed", "9007199254740993").ok());
  EXPECT_EQ(c.seed, 9007199254740993u);
  for (const char* bad : {"18446744073709551616", "1e70", "-3", "2.5", "x", ""}) {
    const Status s = c.set("seed", bad);
    ASSERT_FALSE(s.ok()) << bad;
    EXPECT_NE(s.error().message.find("whole number"), std::string::npos) << s.error().message;
  }
}

}  // namespace
}  // namespace gyrocal

namespace gyrocal {
namespace {

TEST(Random, NormalDeviatesHaveTheNormalMomentsAndTails) {
  Random rng(42);
  const int n = 2000000;
  double sum = 0, sum2 = 0, sum4 = 0;
  int beyond_2 = 0, beyond_tail = 0;
  for (int i = 0; i < n; ++i) {
    const double x = rng.normal();
    sum += x;
    sum2 += x * x;
    sum4 += x * x * x * x;
    beyond_2 += std::abs(x) > 2;
    beyond_tail += x > 3.6;  // inside the ziggurat's tail region (r ≈ 3.44)
  }
  EXPECT_NEAR(sum / n, 0, 0.003);
  EXPECT_NEAR(sum2 / n, 1, 0.004);
  EXPECT_NEAR(sum4 / n, 3, 0.03);
  EXPECT_NEAR(beyond_2 / double(n), 0.0455003, 0.0006);
  EXPECT_NEAR(beyond_tail / double(n), 1.59109e-4, 3e-5);
}

TEST(Random, IsDeterministicForASeed) {
  Random a(7), b(7), c(8);
  for (int i = 0; i < 100; ++i) EXPECT_EQ(a.normal(), b.normal());
  EXPECT_NE(a.next(), c.next());
}

// The simulated unit names itself in the calibration history: the default unit whatever the
// seed's noise and pacing, a preset's unit by its seed.
TEST(SimSource, NamesItsUnit) {
  for (const auto& [spec, identity] : {std::pair<std::string, std::string>{"sim", "sim"},
                                       {"sim,seed=7,realtime=1,speed=20", "sim"},
                                       {"sim,imu=mpu6050,seed=3", "sim:imu=mpu6050,seed=3"},
                                       {"sim,imu=mongoose", "sim:imu=mongoose,seed=1"}}) {
    auto source = open_source(spec);
    ASSERT_TRUE(source.ok()) << source.error().message;
    EXPECT_EQ((*source)->identity(), identity) << spec;
  }
}

}  // namespace
}  // namespace gyrocal
