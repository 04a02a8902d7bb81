#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <random>

#include "core/fit.hpp"
#include "core/fit_nlopt.hpp"
#include "core/geometry.hpp"
#include "core/plan.hpp"

namespace gyrocal {
namespace {

const CalibrationParams kTruth{{0.990, 0.967, 0.987},
                               {0.0061, -0.0125, 0.0033, 0.0052, -0.0078, 0.0021},
                               {0.0227, -0.0218, 0.0543}};

struct Bench {
  double sem_dps = 0.01;
  double placement_deg = 0.0;
  double rate_std_dps = 0.0;
  unsigned seed = 1;
};

// Observations a perfect procedure would make of kTruth, with the stated errors drawn at random.
std::vector<FitObservation> observe(const Plan& plan, const Bench& bench,
                                    const CalibrationParams& truth = kTruth) {
  std::mt19937_64 rng(bench.seed);
  std::normal_distribution<double> normal;
  std::vector<FitObservation> out;
  for (const Step& step : plan.steps) {
    FitObservation o;
    o.step_id = step.id;
    o.role = step.role;
    o.up = up_axis(step);
    o.rate_about_up_dps = nominal_rate_about_up_dps(plan, step);
    o.rate_std_dps = step.role == StepRole::kStatic ? 0 : bench.rate_std_dps;
    const double true_rate = o.rate_about_up_dps + o.rate_std_dps * normal(rng);
    const Eigen::Vector3d axis =
        o.up.cross(Eigen::Vector3d(normal(rng), normal(rng), normal(rng))).normalized();
    const Eigen::Vector3d u_true =
        Eigen::AngleAxisd(bench.placement_deg * std::numbers::pi / 180 * normal(rng), axis) * o.up;
    o.sem_dps = Eigen::Vector3d::Constant(bench.sem_dps);
    o.mean_dps = apply_model(truth, true_rate * u_true) +
                 bench.sem_dps * Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
    out.push_back(o);
  }
  return out;
}

FitOptions options_for(const Bench& bench) {
  FitOptions o;
  o.placement_std_deg = bench.placement_deg;
  return o;
}

// The default plan plus the same steps with the cube turned over: biases well determined.
Plan flipped_plan() {
  Plan plan = default_plan();
  for (size_t i = 0, n = plan.steps.size(); i < n; ++i) {
    Step s = plan.steps[i];
    s.id = "flip-" + s.id;
    s.principal.sign = -1;
    plan.steps.push_back(s);
  }
  return plan;
}

TEST(Fit, RecoversNoiseFreeTruthExactly) {
  Bench bench;
  bench.sem_dps = 0;
  FitOptions options;
  options.placement_std_deg = 0;
  const auto report = fit_calibration(observe(default_plan(), bench), options);
  ASSERT_TRUE(report.ok()) << report.error().message;
  EXPECT_LT((report->params.to_vector() - kTruth.to_vector()).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT(report->rms_dps, 1e-9);
  EXPECT_EQ(report->dof, 15);
}

TEST(Fit, ParametersLieWithinTheirReportedUncertainty) {
  // Over many seeds, the normalised errors must look like N(0, 1): none beyond 4.5, and their
  // RMS near 1 (too small would mean the uncertainty is overstated, too large understated).
  double sum2 = 0;
  int count = 0;
  for (unsigned seed = 1; seed <= 40; ++seed) {
    Bench bench;
    bench.seed = seed;
    bench.placement_deg = 0.05;
    bench.rate_std_dps = 0.02;
    const auto report = fit_calibration(observe(flipped_plan(), bench), options_for(bench));
    ASSERT_TRUE(report.ok());
    const ParamVector z =
        (report->params.to_vector() - kTruth.to_vector()).cwiseQuotient(report->std);
    EXPECT_LT(z.cwiseAbs().maxCoeff(), 4.5) << "seed " << seed;
    sum2 += z.squaredNorm();
    count += kParamCount;
  }
  const double rms = std::sqrt(sum2 / count);
  EXPECT_GT(rms, 0.8);
  EXPECT_LT(rms, 1.25);
}

TEST(Fit, ChiSquareIsConsistentWithTheNoise) {
  double chi2 = 0, dof = 0;
  for (unsigned seed = 1; seed <= 30; ++seed) {
    Bench bench;
    bench.seed = seed;
    const auto report = fit_calibration(observe(default_plan(), bench), options_for(bench));
    ASSERT_TRUE(report.ok());
    chi2 += report->chi2;
    dof += report->dof;
  }
  EXPECT_NEAR(chi2 / dof, 1.0, 0.15);
}

TEST(Fit, ClosedFormAndNloptAgree) {
  Bench bench;
  bench.placement_deg = 0.1;
  const auto observations = observe(default_plan(), bench);
  FitOptions linear = options_for(bench);
  FitOptions nlopt = linear;
  nlopt.method = FitMethod::kNlopt;
  nlopt.nlopt_seed_identity = true;  // from the seed's θ0, not from the answer
  const auto a = fit_calibration(observations, linear);
  const auto b = fit_calibration(observations, nlopt);
  ASSERT_TRUE(a.ok()) << a.error().message;
  ASSERT_TRUE(b.ok()) << b.error().message;
  const ParamVector ta = a->params.to_vector(), tb = b->params.to_vector();
  for (int i = 0; i < kParamCount; ++i)
    EXPECT_LE(std::abs(ta[i] - tb[i]), 1e-8 * std::max(std::abs(ta[i]), a->std[i]))
        << kParamNames[i];
  EXPECT_NEAR(a->chi2, b->chi2, 1e-8 * a->chi2);
}

TEST(Fit, AnalyticGradientMatchesFiniteDifferences) {
  Bench bench;
  std::vector<detail::WhitenedObservation> obs;
  for (const auto& o : observe(default_plan(), bench))
    obs.push_back({o.true_rate_dps(), o.mean_dps, Eigen::Matrix3d::Identity() / 0.3});
  const ParamVector theta = kTruth.to_vector() + ParamVector::Constant(0.01);
  for (FitLoss loss : {FitLoss::kL2, FitLoss::kHuber}) {
    ParamVector g;
    detail::robust_objective(obs, theta, loss, 1.345, &g);
    for (int i = 0; i < kParamCount; ++i) {
      ParamVector up = theta, down = theta;
      const double h = 1e-6;
      up[i] += h;
      down[i] -= h;
      const double fd = (detail::robust_objective(obs, up, loss, 1.345, nullptr) -
                         detail::robust_objective(obs, down, loss, 1.345, nullptr)) /
                        (2 * h);
      EXPECT_NEAR(g[i], fd, 1e-5 * std::max(1.0, std::abs(fd))) << kParamNames[i];
    }
  }
}

TEST(Fit, PredictionJacobianMatchesFiniteDifferences) {
  const Eigen::Vector3d w(-150, 80, 95);
  const auto j = prediction_jacobian(kTruth, w);
  for (int i = 0; i < kParamCount; ++i) {
    ParamVector up = kTruth.to_vector(), down = up;
    up[i] += 1e-7;
    down[i] -= 1e-7;
    const Eigen::Vector3d fd = (apply_model(CalibrationParams::from_vector(up), w) -
                                apply_model(CalibrationParams::from_vector(down), w)) /
                               2e-7;
    EXPECT_LT((j.col(i) - fd).norm(), 1e-5) << kParamNames[i];
  }
}

TEST(Fit, RefusesAPlanThatCannotIdentifyEveryParameter) {
  Plan plan = default_plan();
  plan.steps.resize(3);  // x up, tilted toward z only: nothing ever turns about y
  const auto report = fit_calibration(observe(plan, {}));
  ASSERT_FALSE(report.ok());
  EXPECT_EQ(report.error().code, ErrorCode::kUnidentified);
  const std::string& m = report.error().message;
  EXPECT_NE(m.find("gain ky"), std::string::npos) << m;
  EXPECT_NE(m.find("alpha yz"), std::string::npos) << m;
  EXPECT_EQ(m.find("gain kx"), std::string::npos) << m;
}

TEST(Fit, StaticStepsPinTheBias) {
  Plan with_static = default_plan();
  Step still = with_static.steps[0];
  still.id = "still";
  still.role = StepRole::kStatic;
  with_static.steps.push_back(still);
  const auto plain = fit_calibration(observe(default_plan(), {}));
  const auto pinned = fit_calibration(observe(with_static, {}));
  ASSERT_TRUE(plain.ok() && pinned.ok());
  for (int i = 9; i < 12; ++i) EXPECT_LT(pinned->std[i], 0.2 * plain->std[i]) << kParamNames[i];
}

TEST(Fit, ValidationStepsArePredictedNotFitted) {
  Plan plan = flipped_plan();
  for (Step& s : plan.steps)
    if (s.id.rfind("flip-", 0) == 0 && s.tilt_deg == 30) s.role = StepRole::kValidate;
  const auto report = fit_calibration(observe(plan, {}));
  ASSERT_TRUE(report.ok());
  ASSERT_TRUE(report->validation_rms_dps.has_value());
  EXPECT_EQ(report->dof, 3 * 15 - 12);
  EXPECT_GT(*report->validation_rms_dps, 0.003);
  EXPECT_LT(*report->validation_rms_dps, 0.05);
}

TEST(Fit, NamesTheStepWithAWrongWedge) {
  Bench bench;
  bench.placement_deg = 0.1;
  auto observations = observe(default_plan(), bench);
  // The cube sat on a 40° wedge where the plan said 45°: its measured rate is the 40° one.
  Step wrong = *default_plan().find_step("y-x-45");
  wrong.tilt_deg = 40;
  observations[5].mean_dps = apply_model(kTruth, -200.0 * up_axis(wrong));
  const auto report = fit_calibration(observations, options_for(bench));
  ASSERT_TRUE(report.ok());
  ASSERT_EQ(report->suspect_steps.size(), 1u);
  EXPECT_EQ(report->suspect_steps[0], "y-x-45");
  EXPECT_FALSE(report->trustworthy(0.001));
}

TEST(Fit, CleanDataHasNoSuspects) {
  for (unsigned seed = 1; seed <= 10; ++seed) {
    Bench bench;
    bench.seed = seed;
    bench.placement_deg = 0.1;
    const auto report = fit_calibration(observe(default_plan(), bench), options_for(bench));
    ASSERT_TRUE(report.ok());
    EXPECT_TRUE(report->suspect_steps.empty()) << "seed " << seed;
    ASSERT_TRUE(report->loo_rms_dps.has_value());
  }
}

TEST(Fit, HuberResistsOneOutlierBetterThanL2) {
  Bench bench;
  bench.placement_deg = 0.02;
  auto observations = observe(flipped_plan(), bench);
  observations[4].mean_dps.x() += 3.0;  // a knock during one capture
  FitOptions l2 = options_for(bench);
  l2.method = FitMethod::kNlopt;
  FitOptions huber = l2;
  huber.loss = FitLoss::kHuber;
  const auto a = fit_calibration(observations, l2);
  const auto b = fit_calibration(observations, huber);
  ASSERT_TRUE(a.ok() && b.ok());
  const double err_l2 = (a->params.to_vector() - kTruth.to_vector()).norm();
  const double err_huber = (b->params.to_vector() - kTruth.to_vector()).norm();
  EXPECT_LT(err_huber, 0.5 * err_l2);
}

TEST(Fit, SharedRateUncertaintyWidensOnlyTheGains) {
  const auto observations = observe(default_plan(), {});
  FitOptions shared;
  shared.shared_rate_rel_std = 0.005;
  const auto a = fit_calibration(observations);
  const auto b = fit_calibration(observations, shared);
  ASSERT_TRUE(a.ok() && b.ok());
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(b->std[i], std::hypot(a->std[i], 0.005 * a->params.gain[i]), 1e-12);
  for (int i = 3; i < 12; ++i) EXPECT_EQ(b->std[i], a->std[i]);
}

TEST(Fit, OptionsAreValidated) {
  FitOptions o;
  o.loss = FitLoss::kHuber;
  std::string why;
  EXPECT_FALSE(o.is_valid(&why));
  EXPECT_NE(why.find("nlopt"), std::string::npos);
  EXPECT_FALSE(fit_calibration(observe(default_plan(), {}), o).ok());
}

}  // namespace
}  // namespace gyrocal
