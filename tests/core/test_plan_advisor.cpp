// The plan advisor: its prediction is the fit's own covariance at noise-free observations, and
// the fits of simulated plans scatter as it predicts (Monte Carlo), within 10 % per parameter.
#include <gtest/gtest.h>

#include <cmath>

#include "core/base/random.hpp"
#include "core/checks/capture_stats.hpp"
#include "core/design/plan_advisor.hpp"
#include "core/design/sequential_information.hpp"
#include "core/fit/bias_drift.hpp"
#include "core/fit/fit.hpp"
#include "core/fit/observations.hpp"
#include "core/model/geometry.hpp"
#include "io/sources/sim_source.hpp"
#include "tests/support/fit_bench.hpp"
#include "tests/support/smoke_set.hpp"

namespace gyrocal {
namespace {

PredictionInputs inputs(double noise, double placement_deg) {
  PredictionInputs in;
  in.noise_density_dps_per_sqrt_hz = noise;
  in.placement_deg = placement_deg;
  return in;
}

Plan flipped_and_static_plan() {
  Plan plan = seed_plan();
  plan.name = "flipped+static";
  const size_t n = plan.steps.size();
  for (size_t i = 0; i < n; ++i) {
    Step s = plan.steps[i];
    s.id = "flip-" + s.id;
    s.principal.sign = -1;
    plan.steps.push_back(s);
  }
  Step still = plan.steps.front();
  still.id = "still";
  still.role = StepRole::kStatic;
  still.duration_s = 120;
  plan.steps.push_back(still);
  return plan;
}

// With the bias's random walk (the plan's default K) and without it: the steps taken in the
// plan's order, each after the time to place the cube.
TEST(PlanAdvisor, ThePredictionIsTheFitsCovarianceAtNoiseFreeObservations) {
  const PredictionInputs in = inputs(0.03, 0.2);
  for (const double walk : {0.0, 2e-4, 2e-3}) {
    for (Plan plan : {seed_plan(), flipped_and_static_plan(), default_plan()}) {
      plan.fit.bias_rw_dps_per_sqrt_s = walk;
      std::vector<FitObservation> obs;
      double clock_s = 0;
      for (const Step& s : plan.steps) {
        // A rotating step begins with its static window, a zero-rate reading where the fit
        // uses it.
        const double window_s = s.role == StepRole::kStatic ? 0 : plan.turntable.static_window_s;
        if (s.role == StepRole::kCalibrate && plan.fit.use_static && plan.fit.use_static_windows &&
            window_s > 0) {
          FitObservation w;
          w.step_id = s.id;
          w.role = StepRole::kStatic;
          w.static_window = true;
          w.up = up_axis(s);
          w.mean_dps = Eigen::Vector3d::Zero();
          w.sem_dps = Eigen::Vector3d::Constant(0.03 / std::sqrt(window_s));
          w.start_s = clock_s;
          w.duration_s = window_s;
          obs.push_back(w);
        }
        clock_s += window_s;
        FitObservation o;
        o.step_id = s.id;
        o.role = s.role;
        o.up = up_axis(s);
        o.rate_about_up_dps = s.role == StepRole::kStatic ? 0 : nominal_rate_about_up_dps(plan, s);
        // What a cube tilted by σ_p = 0.2° reads on average: the rate along u shortened to
        // r·(1 − σ_p²).
        o.mean_dps = (1 - std::pow(0.2 * kRadPerDeg, 2)) * o.true_rate_dps();
        o.sem_dps = Eigen::Vector3d::Constant(0.03 / std::sqrt(s.duration_s));
        o.start_s = clock_s;
        o.duration_s = s.duration_s;
        clock_s += s.duration_s + in.setup_s;
        obs.push_back(o);
      }
      FitOptions options;
      options.estimate_placement = false;
      options.placement_std_deg = 0.2;
      options.shared_rate_rel_std = plan.turntable.rpm_std_pct / 100;
      options.estimate_bias_rw = false;
      options.bias_rw_dps_per_sqrt_s = walk;
      auto fit = fit_calibration(obs, options);
      ASSERT_TRUE(fit.ok()) << fit.error().message;
      EXPECT_EQ(fit->bias_drift.modelled, walk > 0);
      auto p = predict_plan(plan, in);
      ASSERT_TRUE(p.ok()) << p.error().message;
      for (int k = 0; k < kParamCount; ++k)
        EXPECT_NEAR(p->std_error[k] / fit->std_error[k], 1.0, 1e-6)
            << plan.name << ", walk " << walk << ": " << kParamNames[k];
    }
  }
}

// Built a step at a time, the information is the stacked system's Jᵀ (Σ + K²·D⊗I₃)⁻¹ J, and a
// candidate judged without appending it is what appending it gives.
TEST(SequentialInformation, IsTheStackedSystemsInformationAStepAtATime) {
  Random rng(17);
  for (const double k : {0.0, 2e-3}) {
    SequentialInformation design(k);
    std::vector<StepTerms> terms;
    std::vector<StepSpan> spans;
    for (int i = 0; i < 7; ++i) {
      StepTerms t;
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < kParamCount; ++c) t.jacobian(r, c) = rng.normal();
      const Eigen::Matrix3d a = Eigen::Matrix3d::Random();
      t.cov = 1e-4 * (a * a.transpose() + Eigen::Matrix3d::Identity());
      const StepSpan span{100.0 + 90.0 * i, 30};
      const ParamCovariance judged = design.with(t, span);
      design.append(t, span);
      EXPECT_LT((judged - design.information()).norm(), 1e-9 * design.information().norm());
      terms.push_back(t);
      spans.push_back(span);
    }
    const auto n = static_cast<Eigen::Index>(terms.size());
    Eigen::MatrixXd sigma = k * k * per_axis(bias_drift_shape(spans, spans.front().start_s));
    Eigen::MatrixXd j(3 * n, kParamCount);
    for (Eigen::Index i = 0; i < n; ++i) {
      sigma.block<3, 3>(3 * i, 3 * i) += terms[static_cast<size_t>(i)].cov;
      j.middleRows<3>(3 * i) = terms[static_cast<size_t>(i)].jacobian;
    }
    const Eigen::MatrixXd stacked = j.transpose() * sigma.ldlt().solve(j);
    EXPECT_LT((stacked - design.information()).norm(), 1e-9 * stacked.norm()) << "K " << k;
  }
}

TEST(PlanAdvisor, TheSeedPlansBiasesAreWeakAndAStaticStepFixesThem) {
  auto p = predict_plan(seed_plan(), inputs(0.03, 0.1));
  ASSERT_TRUE(p.ok()) << p.error().message;
  EXPECT_GT(p->std_error[9], 0.1) << "the nine seed steps pin the biases only to tenths of a °/s";
  ASSERT_FALSE(p->weak.empty());
  for (size_t i = 0; i < p->weak.size(); ++i) {
    if (p->weak[i] < 9) continue;
    ASSERT_TRUE(p->fixes[i].has_value());
    EXPECT_LT(p->fixes[i]->std_after, p->std_error[p->weak[i]] / 10) << kParamNames[p->weak[i]];
  }
  EXPECT_GT(p->condition_number, 10);
  auto better = predict_plan(flipped_and_static_plan(), inputs(0.03, 0.1));
  ASSERT_TRUE(better.ok());
  EXPECT_LT(better->std_error[9], 0.01);
  Plan two = seed_plan();
  two.steps.resize(2);
  auto unidentified = predict_plan(two, {});
  ASSERT_FALSE(unidentified.ok());
  EXPECT_EQ(unidentified.error().code, ErrorCode::kUnidentified);
}

TEST(PlanAdvisor, TheSuggestionBeatsTheSeedPlanForTheSameTime) {
  const PredictionInputs in = inputs(0.03, 0.1);
  auto s = suggest_plan(seed_plan(), in, 20 * 60, kAllPlacements, 60, 60);
  ASSERT_TRUE(s.ok()) << s.error().message;
  for (int k = 9; k < 12; ++k)
    EXPECT_LT(s->prediction.std_error[k], s->default_prediction.std_error[k] / 5) << kParamNames[k];
}

// The default bench: the simulator's noise and placement, each step's rate from its magnetometer.
PredictionInputs default_bench() {
  PredictionInputs in = inputs(SimConfig{}.noise_dps_per_sqrt_hz, SimConfig{}.placement_deg);
  in.magnetometer_rate_rel_std = 3e-5;
  return in;
}

// The default plan's gyro steps come from the advisor's own criterion: the seed's nine
// completed, with the fixture's placements and 20 s steps, until every parameter is within the
// default tolerances; the flipped cube's still steps after them are the accelerometer's.
TEST(PlanAdvisor, TheDefaultPlanIsTheSeedCompletedOnTheDefaultBench) {
  auto done = complete_plan(seed_plan(), default_bench(), kAllPlacements, 20, kDefaultSetupS);
  ASSERT_TRUE(done.ok()) << done.error().message;
  EXPECT_TRUE(done->prediction.weak.empty());
  EXPECT_FALSE(done->before.weak.empty()) << "the seed's nine reach every tolerance already";
  Plan plan = default_plan();
  ASSERT_EQ(plan.steps.size(), done->plan.steps.size() + 3);
  for (size_t i = done->plan.steps.size(); i < plan.steps.size(); ++i)
    EXPECT_EQ(plan.steps[i].id.rfind("flip", 0), 0u) << plan.steps[i].id;
  plan.steps.resize(done->plan.steps.size());
  for (size_t i = 0; i < plan.steps.size(); ++i) {
    const Step &a = plan.steps[i], &b = done->plan.steps[i];
    EXPECT_EQ(a.id, b.id);
    EXPECT_EQ(a.role, b.role);
    EXPECT_EQ(a.duration_s, b.duration_s);
    if (a.role != StepRole::kStatic) {  // a static step's pose does not matter
      EXPECT_EQ(a.principal.name(), b.principal.name());
      EXPECT_EQ(a.secondary.name(), b.secondary.name());
      EXPECT_EQ(a.tilt_deg, b.tilt_deg);
    }
  }
  auto seed = predict_plan(seed_plan(), default_bench());
  ASSERT_TRUE(seed.ok());
  EXPECT_GT(seed->std_error[9], seed_plan().fit.max_bias_std_dps) << "the seed's biases are weak";
}

// A plan that already reaches every tolerance is not lengthened.
TEST(PlanAdvisor, ACompletePlanGetsNothingAdded) {
  auto done = complete_plan(default_plan(), default_bench(), kAllPlacements, 20, kDefaultSetupS);
  ASSERT_TRUE(done.ok());
  EXPECT_TRUE(done->added.empty());
  EXPECT_EQ(done->added_s, 0);
}

// The suggestion for a budget stops as soon as every parameter is within its tolerance: one
// step fewer would leave one beyond (the least time the greedy design finds).
TEST(PlanAdvisor, TheSuggestionReachesEveryToleranceAndStopsThere) {
  auto s = suggest_plan(seed_plan(), default_bench(), 30 * 60, kAllPlacements, 60, 60);
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_TRUE(s->prediction.weak.empty());
  EXPECT_LT(s->plan.steps.size(), 15u) << "the whole budget was spent";
  Plan shorter = s->plan;
  shorter.steps.pop_back();
  auto less = predict_plan(shorter, default_bench());
  EXPECT_TRUE(!less.ok() || !less->weak.empty());
}

// What no step can fix stops the completion instead of lengthening the plan without end: the
// gains' shared rpm uncertainty without a magnetometer.
TEST(PlanAdvisor, TheCompletionStopsAtWhatNoStepChanges) {
  auto done = complete_plan(seed_plan(), inputs(0.03, 0.1), kAllPlacements, 20, kDefaultSetupS);
  ASSERT_TRUE(done.ok());
  EXPECT_LE(done->added.size(), 2u);
  for (int k = 9; k < 12; ++k) EXPECT_LT(done->prediction.std_error[k], 0.02) << kParamNames[k];
  EXPECT_GT(done->prediction.std_error[0], 0.002) << "the gains stay limited by the rpm";
}

// The simulated bench with only what the fit models: white noise, the placement error, the
// turntable's speed error (drawn per run, as the plan's rpm_std_pct says), and the bias's
// random walk at the plan's K.
SimConfig modelled_bench(double noise, double placement_deg, uint64_t seed, double rpm_error_pct,
                         double bias_rw_dps_per_sqrt_s) {
  SimConfig c;
  c.seed = seed;
  c.rate_hz = 10;
  c.noise_dps_per_sqrt_hz = noise;
  c.placement_deg = placement_deg;
  c.lsb_dps = 0;
  c.bias_rw_dps_per_sqrt_s = bias_rw_dps_per_sqrt_s;
  c.setup_s = PredictionInputs{}.setup_s;
  c.bias_tc_dps_per_c = Eigen::Vector3d::Zero();
  c.ripple_dps = 0;
  c.rpm_drift_pct_per_min = 0;
  c.rpm_error_pct = rpm_error_pct;
  c.mag = false;
  c.temp = false;
  return c;
}

void expect_spread_as_predicted(const Plan& plan, double noise, double placement_deg, int runs,
                                double tolerance) {
  auto predicted = predict_plan(plan, inputs(noise, placement_deg));
  ASSERT_TRUE(predicted.ok()) << predicted.error().message;
  Random draws(77);
  ParamVector sum_sq = ParamVector::Zero();
  const ParamVector truth = SimConfig{}.truth.to_vector();
  std::vector<Sample> buffer(4096);
  for (int run = 0; run < runs; ++run) {
    SimSource sim(modelled_bench(noise, placement_deg, 1000 + static_cast<uint64_t>(run),
                                 plan.turntable.rpm_std_pct * draws.normal(),
                                 plan.fit.bias_rw_dps_per_sqrt_s),
                  "sim");
    std::vector<CaptureSummary> summaries;
    std::vector<CapturedStep> captured;
    summaries.reserve(plan.steps.size());
    // The samples go to the statistics directly, without the capture's settling: the platter
    // turns from each step's first sample, no static window before it.
    Plan bench_plan = plan;
    bench_plan.turntable.static_window_s = 0;
    for (const Step& step : bench_plan.steps) {
      ASSERT_TRUE(sim.begin_step(bench_plan, step).ok());
      CaptureStats stats({sim.nominal_rate_hz(), sim.full_scale_dps(), false}, sim.channels());
      std::optional<double> first_t_s;  // the simulator's samples are stamped in bench time
      for (;;) {
        auto r = sim.read(buffer, std::chrono::milliseconds(100));
        ASSERT_TRUE(r.ok());
        if (r->step_ended) break;
        if (r->samples > 0 && !first_t_s) first_t_s = buffer[0].t_s;
        for (size_t i = 0; i < r->samples; ++i) stats.add(buffer[i]);
      }
      summaries.push_back(stats.summary());
      summaries.back().clock_start_s = first_t_s;
    }
    for (size_t i = 0; i < plan.steps.size(); ++i)
      captured.push_back({&plan.steps[i], summaries[i],
                          choose_reference_rate(plan, plan.steps[i], std::nullopt, std::nullopt),
                          std::nullopt});
    FitOptions options = fit_options_for(plan, captured);
    options.p_value_draws = 50;
    auto fit = fit_calibration(make_observations(captured, plan.fit.use_static), options);
    ASSERT_TRUE(fit.ok()) << fit.error().message;
    sum_sq += (fit->params.to_vector() - truth).cwiseAbs2();
  }
  const ParamVector spread = (sum_sq / runs).cwiseSqrt();
  for (int k = 0; k < kParamCount; ++k)
    EXPECT_NEAR(spread[k] / predicted->std_error[k], 1.0, tolerance)
        << plan.name << " " << kParamNames[k] << ": spread " << spread[k] << ", predicted "
        << predicted->std_error[k];
}

// 800 runs: a spread's sampling error is 2.5 %, so 10 % is four of them. The sanitizer build's
// smoke set draws 50 against four of its own, 40 %.
constexpr int kRuns = testing::runs_for_build(800, 50);
const double kTolerance = testing::tolerance_at(0.10, 800, kRuns);

TEST(PlanAdvisorMonteCarlo, TheSeedPlansFitsScatterAsPredicted) {
  expect_spread_as_predicted(seed_plan(), 0.03, 0.1, kRuns, kTolerance);
}

TEST(PlanAdvisorMonteCarlo, AFlippedAndStaticPlansFitsScatterAsPredicted) {
  expect_spread_as_predicted(flipped_and_static_plan(), 0.03, 0.1, kRuns, kTolerance);
}

}  // namespace
}  // namespace gyrocal
