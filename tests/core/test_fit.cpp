#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <random>

#include "core/fit/fit.hpp"
#include "core/fit/fit_nlopt.hpp"
#include "core/fit/observations.hpp"
#include "core/model/geometry.hpp"
#include "core/model/plan.hpp"
#include "tests/support/fit_bench.hpp"

namespace gyrocal {
namespace {

using testing::Bench;
using testing::flipped_plan;
using testing::kTruth;
using testing::observe;
using testing::options_for;

TEST(Fit, RecoversNoiseFreeTruthExactly) {
  Bench bench;
  bench.sem_dps = 0;
  FitOptions options;
  options.placement_std_deg = 0;
  const auto report = fit_calibration(observe(seed_plan(), bench), options);
  ASSERT_TRUE(report.ok()) << report.error().message;
  EXPECT_LT((report->params.to_vector() - kTruth.to_vector()).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT(report->rms_dps, 1e-9);
  EXPECT_EQ(report->dof, 3 * 9 - 12 - 1);  // one for σ_p, estimated
  EXPECT_TRUE(report->placement.estimated);
  EXPECT_LT(report->placement.std_deg, 1e-6);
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
        (report->params.to_vector() - kTruth.to_vector()).cwiseQuotient(report->std_error);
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
    const auto report = fit_calibration(observe(seed_plan(), bench), options_for(bench));
    ASSERT_TRUE(report.ok());
    chi2 += report->chi2;
    dof += report->dof;
  }
  EXPECT_NEAR(chi2 / dof, 1.0, 0.15);
}

TEST(Fit, ClosedFormAndNloptAgree) {
  Bench bench;
  bench.placement_deg = 0.1;
  const auto observations = observe(seed_plan(), bench);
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
    EXPECT_LE(std::abs(ta[i] - tb[i]), 1e-8 * std::max(std::abs(ta[i]), a->std_error[i]))
        << kParamNames[i];
  EXPECT_NEAR(a->chi2, b->chi2, 1e-8 * a->chi2);
}

TEST(Fit, AnalyticGradientMatchesFiniteDifferences) {
  Bench bench;
  detail::WhitenedSteps obs;
  const auto observed = observe(seed_plan(), bench);
  obs.mean_dps.resize(static_cast<Eigen::Index>(3 * observed.size()));
  for (size_t i = 0; i < observed.size(); ++i) {
    obs.true_rate_dps.push_back(observed[i].true_rate_dps());
    obs.mean_dps.segment<3>(static_cast<Eigen::Index>(3 * i)) = observed[i].mean_dps;
  }
  // Correlated across steps, as the bias's wander makes them: a lower-triangular whitener.
  const auto rows = obs.mean_dps.size();
  obs.whitener = Eigen::MatrixXd::Identity(rows, rows) / 0.3;
  for (Eigen::Index r = 1; r < rows; ++r) obs.whitener(r, r - 1) = -0.05;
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
  Plan plan = seed_plan();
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
  const Plan with_static = testing::seed_plan_with_still_step(20);
  Bench bench;
  bench.placement_deg = 0.1;  // tilts that the biases, turning one way only, cannot tell apart
  const auto plain = fit_calibration(observe(seed_plan(), bench));
  const auto pinned = fit_calibration(observe(with_static, bench));
  ASSERT_TRUE(plain.ok() && pinned.ok());
  for (int i = 9; i < 12; ++i)
    EXPECT_LT(pinned->std_error[i], 0.2 * plain->std_error[i]) << kParamNames[i];
}

TEST(Fit, ValidationStepsArePredictedNotFitted) {
  Plan plan = flipped_plan();
  for (Step& s : plan.steps)
    if (s.id.rfind("flip-", 0) == 0 && s.tilt_deg == 30) s.role = StepRole::kValidate;
  const auto report = fit_calibration(observe(plan, {}));
  ASSERT_TRUE(report.ok());
  ASSERT_TRUE(report->validation_rms_dps.has_value());
  EXPECT_EQ(report->dof, 3 * 15 - 12 - 1);
  EXPECT_GT(*report->validation_rms_dps, 0.003);
  EXPECT_LT(*report->validation_rms_dps, 0.05);
}

TEST(Fit, NamesTheStepWithAWrongWedge) {
  Bench bench;
  bench.placement_deg = 0.1;
  auto observations = observe(seed_plan(), bench);
  // The cube sat on a 40° wedge where the plan said 45°: its measured rate is the 40° one.
  Step wrong = *seed_plan().find_step("y-x-45");
  wrong.tilt_deg = 40;
  observations[5].mean_dps = apply_model(kTruth, -200.0 * up_axis(wrong));
  const auto report = fit_calibration(observations, options_for(bench));
  ASSERT_TRUE(report.ok());
  ASSERT_EQ(report->suspect_steps.size(), 1u);
  EXPECT_EQ(report->suspect_steps[0], "y-x-45");
  EXPECT_EQ(report->verdict.status, VerdictStatus::kNotTrustworthy);
  EXPECT_FALSE(report->verdict.accepted);
  bool named = false;  // the reason names the step and its leave-one-out z
  for (const auto& r : report->verdict.reasons)
    named |=
        r.find("y-x-45") != std::string::npos && r.find("standard errors") != std::string::npos;
  EXPECT_TRUE(named);
}

TEST(Fit, CleanDataHasNoSuspects) {
  for (unsigned seed = 1; seed <= 10; ++seed) {
    Bench bench;
    bench.seed = seed;
    bench.placement_deg = 0.1;
    const auto report = fit_calibration(observe(seed_plan(), bench), options_for(bench));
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
  const auto observations = observe(seed_plan(), {});
  FitOptions shared;
  shared.shared_rate_rel_std = 0.005;
  const auto a = fit_calibration(observations);
  const auto b = fit_calibration(observations, shared);
  ASSERT_TRUE(a.ok() && b.ok());
  for (int i = 0; i < 3; ++i)
    EXPECT_NEAR(b->std_error[i], std::hypot(a->std_error[i], 0.005 * a->params.gain[i]), 1e-12);
  for (int i = 3; i < 12; ++i) EXPECT_EQ(b->std_error[i], a->std_error[i]);
}

TEST(Fit, OptionsAreValidated) {
  FitOptions o;
  o.loss = FitLoss::kHuber;
  const Status valid = validate_fit_options(o);
  ASSERT_FALSE(valid.ok());
  EXPECT_NE(valid.error().message.find("nlopt"), std::string::npos);
  EXPECT_FALSE(fit_calibration(observe(seed_plan(), {}), o).ok());
}

TEST(FitOptionsFor, UseStaticFalseKeepsStaticStepsOutOfTheTemperatureModel) {
  // Rotating steps at 25 °C and a still record at 30 °C: with the still step fitted, the bias
  // is modelled against temperature; left out, it must not switch that model on.
  Plan plan = testing::seed_plan_with_still_step(20);
  std::vector<CapturedStep> steps;
  for (const Step& step : plan.steps) {
    CapturedStep c{&step, {}, {}, {}};
    c.capture.temp_mean_c = step.role == StepRole::kStatic ? 30.0 : 25.0;
    steps.push_back(c);
  }
  EXPECT_TRUE(fit_options_for(plan, steps).temperature_reference_c.has_value());
  plan.fit.use_static = false;
  EXPECT_FALSE(fit_options_for(plan, steps).temperature_reference_c.has_value());
}

// Four steps (x, y, z up and a still one) determine all twelve parameters with nothing left:
// the fit is "not checked" — not trustworthy, unless the plan accepts it.
Plan four_step_plan() {
  Plan plan = seed_plan();
  plan.steps = {plan.steps[0], plan.steps[3], plan.steps[6], plan.steps[0]};
  plan.steps[3].id = "still";
  plan.steps[3].role = StepRole::kStatic;
  return plan;
}

TEST(Verdict, NoDegreeOfFreedomIsNotChecked) {
  const auto report = fit_calibration(observe(four_step_plan(), {}));
  ASSERT_TRUE(report.ok()) << report.error().message;
  EXPECT_EQ(report->dof, 0);
  EXPECT_FALSE(report->p_value.has_value());
  EXPECT_EQ(report->verdict.status, VerdictStatus::kNotChecked);
  EXPECT_FALSE(report->verdict.accepted);
  ASSERT_FALSE(report->verdict.reasons.empty());
  EXPECT_NE(report->verdict.reasons[0].find("no degree of freedom"), std::string::npos);
  EXPECT_FALSE(report->placement.estimated);  // too few dof: the prior, and a warning says so
  ASSERT_FALSE(report->verdict.warnings.empty());
  FitOptions accepting;
  accepting.verdict.accept_unchecked = true;
  const auto accepted = fit_calibration(observe(four_step_plan(), {}), accepting);
  ASSERT_TRUE(accepted.ok());
  EXPECT_EQ(accepted->verdict.status, VerdictStatus::kNotChecked);
  EXPECT_TRUE(accepted->verdict.accepted);
}

TEST(Verdict, OverStatedNoiseWarnsButDoesNotCondemn) {
  auto observations = observe(seed_plan(), {});
  for (auto& o : observations) o.sem_dps *= 20;  // the captures claim 20× their real noise
  FitOptions options;  // consistency alone: the seed's nine cannot reach the bias tolerance
  options.verdict.accept_weak = {ParamBlock::kGain, ParamBlock::kAlpha, ParamBlock::kBias};
  const auto report = fit_calibration(observations, options);
  ASSERT_TRUE(report.ok());
  ASSERT_TRUE(report->p_value.has_value());
  EXPECT_GT(*report->p_value, 0.999);
  EXPECT_EQ(report->verdict.status, VerdictStatus::kTrustworthy);
  EXPECT_TRUE(report->verdict.consistent);
  bool said = false;
  for (const std::string& w : report->verdict.warnings)
    said = said || w.find("over-stated") != std::string::npos;
  EXPECT_TRUE(said);
}

TEST(Verdict, UnderStatedNoiseIsNotTrustworthy) {
  auto observations = observe(seed_plan(), {});
  for (auto& o : observations) o.sem_dps /= 10;  // along u nothing else explains the scatter
  const auto report = fit_calibration(observations);
  ASSERT_TRUE(report.ok());
  EXPECT_LT(*report->p_value, 0.001);
  EXPECT_EQ(report->verdict.status, VerdictStatus::kNotTrustworthy);
  EXPECT_NE(report->verdict.reasons[0].find("p-value"), std::string::npos);
}

TEST(Verdict, FailedStepsAreNamedAndCondemn) {
  FitOptions options;
  options.failed_steps = {"x-z-45"};
  const auto report = fit_calibration(observe(seed_plan(), {}), options);
  ASSERT_TRUE(report.ok());
  EXPECT_EQ(report->verdict.status, VerdictStatus::kNotTrustworthy);
  ASSERT_EQ(report->suspect_steps.size(), 1u);
  EXPECT_EQ(report->suspect_steps[0], "x-z-45");
  EXPECT_NE(report->verdict.reasons[0].find("x-z-45"), std::string::npos);
}

}  // namespace
}  // namespace gyrocal
