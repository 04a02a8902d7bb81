// Monte Carlo: the fit's figures of its own accuracy mean what they say. Over many draws of the
// same bench, the reported 95 % intervals (ci95: Student's t × std, σ_p being estimated) cover
// the truth 95 % of the time, the errors in their standard errors have an RMS of 1, and the
// p-values are uniform when the model is right —
// for a precise fixture, the plan's expected one, and a crooked one, with σ_p estimated.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "core/fit/bias_drift.hpp"
#include "core/fit/dense_reml.hpp"
#include "core/fit/fit.hpp"
#include "core/fit/variance_component.hpp"
#include "core/model/plan.hpp"
#include "tests/support/fit_bench.hpp"
#include "tests/support/monte_carlo.hpp"
#include "tests/support/smoke_set.hpp"

namespace gyrocal {
namespace {

using testing::Bench;
using testing::kTruth;
using testing::observe;

using testing::ks_critical_1pct;
using testing::ks_uniform_distance;

struct GroupStats {
  int covered = 0, count = 0;
  double sum_z2 = 0;
  double coverage() const { return static_cast<double>(covered) / count; }
  double rms_z() const { return std::sqrt(sum_z2 / count); }
};

struct MonteCarlo {
  GroupStats gain, alpha, bias;
  std::vector<double> p_values;
  double mean_placement_deg = 0;
};

MonteCarlo run_monte_carlo(const Plan& plan, double placement_deg, double prior_deg, int draws) {
  MonteCarlo mc;
  for (int seed = 1; seed <= draws; ++seed) {
    Bench bench;
    bench.seed = static_cast<unsigned>(seed) * 7919u + static_cast<unsigned>(placement_deg * 1e4);
    bench.placement_deg = placement_deg;
    FitOptions options;
    options.placement_std_deg = prior_deg;  // only a starting point: σ_p is estimated
    const auto report = fit_calibration(observe(plan, bench), options);
    EXPECT_TRUE(report.ok());
    if (!report.ok()) continue;
    const ParamVector error = report->params.to_vector() - kTruth.to_vector();
    const ParamVector z = error.cwiseQuotient(report->std_error);
    for (int i = 0; i < kParamCount; ++i) {
      GroupStats& g = i < 3 ? mc.gain : i < 9 ? mc.alpha : mc.bias;
      g.covered += std::abs(error[i]) <= report->ci95[i];
      ++g.count;
      g.sum_z2 += z[i] * z[i];
    }
    if (report->p_value) mc.p_values.push_back(*report->p_value);
    mc.mean_placement_deg += report->placement.std_deg / draws;
  }
  return mc;
}

// The full Monte Carlo's draws; the sanitizer build's smoke set draws a quarter
// (tests/support/smoke_set.hpp), judged at its own sampling error.
constexpr int kFullDraws = 160;
constexpr int kDraws = testing::runs_for_build(kFullDraws, 40);
double at_draws(double tolerance) {
  return testing::tolerance_at(tolerance, kFullDraws, kDraws);
}

void expect_calibrated(const MonteCarlo& mc, const std::string& bench) {
  for (const auto& [name, g] :
       {std::pair{"gain", &mc.gain}, std::pair{"alpha", &mc.alpha}, std::pair{"bias", &mc.bias}}) {
    EXPECT_NEAR(g->coverage(), 0.95, at_draws(0.03)) << bench << ": " << name;
    EXPECT_GT(g->rms_z(), 1 - at_draws(0.15)) << bench << ": " << name << " std over-stated";
    EXPECT_LT(g->rms_z(), 1 + at_draws(0.15)) << bench << ": " << name << " std under-stated";
  }
  EXPECT_LT(ks_uniform_distance(mc.p_values), ks_critical_1pct(mc.p_values.size()))
      << bench << ": p-values not uniform";
}

TEST(Uncertainty, PreciseFixtureGetsCaptureNoiseSizedErrors) {
  const MonteCarlo mc = run_monte_carlo(seed_plan(), 0.0, 0.1, kDraws);
  expect_calibrated(mc, "placement 0");
  EXPECT_LT(mc.mean_placement_deg, 0.01);  // the prior (0.1°) is not what the fit used
}

TEST(Uncertainty, ExpectedFixtureIsCalibrated) {
  const MonteCarlo mc = run_monte_carlo(seed_plan(), 0.1, 0.1, kDraws);
  expect_calibrated(mc, "placement 0.1");
  EXPECT_NEAR(mc.mean_placement_deg, 0.1, at_draws(0.015));
}

TEST(Uncertainty, CrookedFixtureIsCalibratedAndNotCondemned) {
  const MonteCarlo mc = run_monte_carlo(seed_plan(), 0.3, 0.1, kDraws);
  expect_calibrated(mc, "placement 0.3");
  EXPECT_NEAR(mc.mean_placement_deg, 0.3, at_draws(0.04));
  const auto condemned =
      std::count_if(mc.p_values.begin(), mc.p_values.end(), [](double p) { return p < 0.001; });
  EXPECT_LE(condemned, 2);
}

TEST(Uncertainty, FlippedPlanIsCalibrated) {
  // Twice the steps, biases well determined: the same honesty with a different design.
  expect_calibrated(run_monte_carlo(testing::flipped_plan(), 0.1, 0.1, kDraws / 2),
                    "flipped plan, placement 0.1");
}

TEST(Uncertainty, ThePlacementStdErrorMatchesItsSpread) {
  std::vector<double> estimates;
  double sum_reported = 0;
  constexpr int kSeeds = testing::runs_for_build(120, 30);
  for (unsigned seed = 1; seed <= kSeeds; ++seed) {
    Bench bench;
    bench.seed = 5000 + seed;
    bench.placement_deg = 0.2;
    const auto report = fit_calibration(observe(testing::flipped_plan(), bench), {});
    ASSERT_TRUE(report.ok());
    ASSERT_TRUE(report->placement.std_std_deg.has_value());
    estimates.push_back(report->placement.std_deg);
    sum_reported += *report->placement.std_std_deg;
  }
  double mean = 0, var = 0;
  for (double e : estimates) mean += e / estimates.size();
  for (double e : estimates) var += (e - mean) * (e - mean) / (estimates.size() - 1);
  const double reported = sum_reported / estimates.size();
  EXPECT_NEAR(mean, 0.2, testing::tolerance_at(0.01, 120, kSeeds));
  EXPECT_NEAR(reported / std::sqrt(var), 1.0, testing::tolerance_at(0.2, 120, kSeeds));
}

TEST(Uncertainty, ValidationZScoresIncludeTheParametersUncertainty) {
  // The held-out steps' z must be N(0, 1): without the calibration's own uncertainty at their
  // rate they would be too large.
  Plan plan = testing::flipped_plan();
  for (Step& s : plan.steps)
    if (s.id.rfind("flip-", 0) == 0) s.role = StepRole::kValidate;
  double sum_z2 = 0;
  int n = 0;
  constexpr int kSeeds = testing::runs_for_build(100, 25);
  for (unsigned seed = 1; seed <= kSeeds; ++seed) {
    Bench bench;
    bench.seed = 9000 + seed;
    bench.placement_deg = 0.05;
    const auto report = fit_calibration(observe(plan, bench), {});
    ASSERT_TRUE(report.ok());
    for (const StepResidual& r : report->steps)
      if (r.validation_z) {
        sum_z2 += r.validation_z->squaredNorm();
        n += 3;
      }
  }
  EXPECT_NEAR(std::sqrt(sum_z2 / n), 1.0, testing::tolerance_at(0.1, 100, kSeeds));
}

TEST(Uncertainty, HuberCovarianceIsNotInflatedByOneOutlier) {
  // One knocked capture: the L2 fit's χ² is huge, but a robust covariance judges the
  // parameters by the bounded influence the outlier has, not by it.
  Bench bench;
  bench.placement_deg = 0.02;
  auto clean = observe(testing::flipped_plan(), bench);
  auto knocked = clean;
  knocked[4].mean_dps.x() += 3.0;
  FitOptions huber;
  huber.method = FitMethod::kNlopt;
  huber.loss = FitLoss::kHuber;
  huber.estimate_placement = false;
  huber.placement_std_deg = 0.02;
  const auto a = fit_calibration(clean, huber);
  const auto b = fit_calibration(knocked, huber);
  ASSERT_TRUE(a.ok() && b.ok());
  for (int i = 0; i < kParamCount; ++i) {
    EXPECT_LT(b->std_error[i], 2.5 * a->std_error[i]) << kParamNames[i];  // χ²/dof would give 100×
    EXPECT_GT(b->std_error[i], 0.7 * a->std_error[i]) << kParamNames[i];
  }
}

TEST(VarianceComponent, RemlRecoversAKnownVarianceWithoutBias) {
  // y = β0 + e with cov = I + λ·diag(1, 1, 0) per block: λ seen in two of the three rows.
  std::mt19937_64 rng(3);
  std::normal_distribution<double> normal;
  const double lambda = 4.0;
  double sum = 0, sum_std = 0, sum2 = 0;
  const int runs = 300;
  for (int run = 0; run < runs; ++run) {
    std::vector<VarianceBlock> blocks;
    for (int i = 0; i < 12; ++i) {
      VarianceBlock b;
      b.z = Eigen::Vector4d(1, normal(rng), normal(rng), normal(rng));
      b.b = Eigen::Vector3d(1, 1, 0).asDiagonal();
      for (int k = 0; k < 3; ++k)
        b.y[k] = 2 * b.z[0] + 0.5 * b.z[1] + normal(rng) * std::sqrt(1 + lambda * b.b(k, k));
      blocks.push_back(b);
    }
    const VarianceFit fit = fit_variance_component(blocks, 1.0);
    ASSERT_TRUE(fit.ok);
    sum += fit.lambda;
    sum2 += fit.lambda * fit.lambda;
    sum_std += fit.lambda_std;
  }
  const double mean = sum / runs, sd = std::sqrt(sum2 / runs - mean * mean);
  EXPECT_NEAR(mean, lambda, 3 * sd / std::sqrt(runs) + 0.05);
  EXPECT_NEAR(sum_std / runs / sd, 1.0, 0.2);
}

// The blocks stacked as one dense model, their λ-shape its one component.
DenseModel dense_model_of(const std::vector<VarianceBlock>& blocks) {
  DenseModel m;
  const auto rows = static_cast<Eigen::Index>(3 * blocks.size());
  m.x = Eigen::MatrixXd::Zero(rows, 3 * blocks.front().z.size());
  m.y.resize(rows);
  m.a = Eigen::MatrixXd::Zero(rows, rows);
  Eigen::MatrixXd b_shape = Eigen::MatrixXd::Zero(rows, rows);
  for (size_t i = 0; i < blocks.size(); ++i) {
    const auto at = static_cast<Eigen::Index>(3 * i);
    m.x.middleRows(at, 3) = block_regressor(blocks[i]);
    m.y.segment<3>(at) = blocks[i].y;
    m.a.block<3, 3>(at, at) = blocks[i].a;
    b_shape.block<3, 3>(at, at) = blocks[i].b;
  }
  m.shapes = {b_shape};
  return m;
}

// The dense REML, with the drift's component held at 0, is the block-by-block one: the same λ,
// β and covariance, and the same climb (core/fit/reml_ascent.hpp) step for step, which holds
// the block algebra's observed information to the dense one's.
TEST(VarianceComponent, DenseRemlWithoutDriftIsTheBlockRemlsAnswer) {
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal;
  std::vector<VarianceBlock> blocks;
  for (int i = 0; i < 10; ++i) {
    VarianceBlock b;
    b.z = Eigen::Vector4d(normal(rng), normal(rng), normal(rng), 1);
    b.b = Eigen::Vector3d(1, 0.5, 0).asDiagonal();
    for (int k = 0; k < 3; ++k) b.y[k] = b.z[k] + normal(rng) * std::sqrt(1 + 3 * b.b(k, k));
    blocks.push_back(b);
  }
  DenseModel m = dense_model_of(blocks);
  m.shapes.push_back(Eigen::MatrixXd::Identity(m.y.size(), m.y.size()));
  const VarianceFit block = fit_variance_component(blocks, 1.0);
  const DenseFit dense = fit_dense_reml(m, Eigen::Vector2d(1.0, 0.0), {true, false});
  ASSERT_TRUE(block.ok && dense.ok);
  EXPECT_NEAR(dense.theta[0], block.lambda, 1e-6 * block.lambda);
  EXPECT_EQ(dense.theta[1], 0.0);
  EXPECT_NEAR(std::sqrt(dense.theta_cov(0, 0)), block.lambda_std, 1e-5 * block.lambda_std);
  EXPECT_LT((dense.beta - block.beta).cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_LT((dense.beta_cov - block.beta_cov).cwiseAbs().maxCoeff(), 1e-8);
  EXPECT_NEAR(dense.chi2, block.chi2, 1e-8 * block.chi2);
  EXPECT_EQ(dense.iterations, block.iterations);
  EXPECT_LE(block.iterations, 5) << "Newton's steps";
}

// The derivatives the climb steps by, from both algebras at the same λ: the same, and the
// observed information the score's slope (central differences).
TEST(VarianceComponent, TheScoreAndInformationAreTheLikelihoodsDerivatives) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> normal;
  std::vector<VarianceBlock> blocks;
  for (int i = 0; i < 9; ++i) {
    VarianceBlock b;
    b.z = Eigen::Matrix<double, 5, 1>(normal(rng), normal(rng), normal(rng), 1, normal(rng));
    // Each step its own shapes, as placements on different poses have (the same shape on
    // every step would leave the information's regression term at 0).
    const Eigen::Vector3d u = Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized();
    b.b = Eigen::Matrix3d::Identity() - u * u.transpose();
    b.a = Eigen::Vector3d(1 + i % 3, 2, 0.5 + 0.1 * i).asDiagonal();
    const Eigen::LLT<Eigen::Matrix3d> v(b.a + 2 * b.b);
    b.y = v.matrixL() * Eigen::Vector3d(normal(rng), normal(rng), normal(rng));
    for (int k = 0; k < 3; ++k) b.y[k] += b.z[k];
    blocks.push_back(b);
  }
  const DenseModel m = dense_model_of(blocks);
  for (double lambda : {0.3, 2.0, 7.0}) {
    const RemlPoint block = variance_component_point(blocks, lambda);
    const RemlPoint dense = dense_reml_point(m, Eigen::VectorXd::Constant(1, lambda));
    ASSERT_TRUE(block.ok && dense.ok);
    EXPECT_NEAR(block.log_lik - dense.log_lik, 0.0, 1e-9 * std::abs(dense.log_lik));
    EXPECT_NEAR(block.score[0], dense.score[0], 1e-9 * std::abs(dense.score[0]) + 1e-12);
    EXPECT_NEAR(block.expected(0, 0), dense.expected(0, 0), 1e-9 * dense.expected(0, 0));
    EXPECT_NEAR(block.observed(0, 0), dense.observed(0, 0), 1e-9 * std::abs(dense.observed(0, 0)));
    const double h = 1e-4 * lambda;
    const double slope = (variance_component_point(blocks, lambda + h).score[0] -
                          variance_component_point(blocks, lambda - h).score[0]) /
                         (2 * h);
    EXPECT_NEAR(block.observed(0, 0), -slope, 1e-5 * std::abs(slope)) << "λ " << lambda;
    const double rise = (variance_component_point(blocks, lambda + h).log_lik -
                         variance_component_point(blocks, lambda - h).log_lik) /
                        (2 * h);
    EXPECT_NEAR(block.score[0], rise, 1e-5 * std::abs(block.expected(0, 0)));
  }
}

// Without its bound (Bound::kPositiveDefinite) REML goes below 0 where the scatter is smaller
// than the known part explains: at a true λ of 0 the bounded estimate is 0 in about half the
// fits, the unbounded one is about as often below as above and centred on 0; where the bounded
// one is above 0 the two are the same; and the dense algebra gives the block one's answer.
TEST(VarianceComponent, UnboundedRemlIsCentredOnAZeroComponentAndDenseAgrees) {
  std::mt19937_64 rng(17);
  std::normal_distribution<double> normal;
  constexpr int kRuns = 400;
  int at_bound = 0, below = 0;
  double sum = 0, sum2 = 0;
  for (int run = 0; run < kRuns; ++run) {
    std::vector<VarianceBlock> blocks;
    for (int i = 0; i < 10; ++i) {
      VarianceBlock b;
      b.z = Eigen::Vector4d(normal(rng), normal(rng), normal(rng), 1);
      b.b = Eigen::Vector3d(0.5, 0.5, 0).asDiagonal();
      for (int k = 0; k < 3; ++k) b.y[k] = b.z[k] + normal(rng);
      blocks.push_back(b);
    }
    const VarianceFit bounded = fit_variance_component(blocks, 0.1);
    const VarianceFit free = fit_variance_component(blocks, 0.1, Bound::kPositiveDefinite);
    ASSERT_TRUE(bounded.ok && free.ok);
    at_bound += bounded.lambda == 0;
    below += free.lambda < 0;
    sum += free.lambda;
    sum2 += free.lambda * free.lambda;
    if (bounded.lambda > 0) {
      EXPECT_NEAR(free.lambda, bounded.lambda, 1e-5);
      EXPECT_NEAR(free.chi2, bounded.chi2, 1e-8 * bounded.chi2);
    } else {
      EXPECT_LT(free.lambda, 0);
      EXPECT_GT(free.chi2, bounded.chi2) << "χ² grows as V shrinks";
    }
    if (run % 40 != 0) continue;
    const DenseModel m = dense_model_of(blocks);
    const DenseFit dense =
        fit_dense_reml(m, Eigen::VectorXd::Constant(1, 0.1), {true}, Bound::kPositiveDefinite);
    ASSERT_TRUE(dense.ok);
    EXPECT_NEAR(dense.theta[0], free.lambda, 1e-5);
    EXPECT_NEAR(dense.chi2, free.chi2, 1e-6 * free.chi2);
  }
  const double mean = sum / kRuns, sd = std::sqrt(sum2 / kRuns - mean * mean);
  EXPECT_NEAR(mean, 0.0, 3 * sd / std::sqrt(kRuns));
  EXPECT_NEAR(below / double(kRuns), 0.5, 0.1);
  EXPECT_NEAR(at_bound / double(kRuns), 0.5, 0.1);
}

// D is the covariance of a random walk's averages over the steps' spans, per unit K²: checked
// against a walk simulated finely over three steps with setups between them.
TEST(BiasDrift, ShapeIsTheCovarianceOfTheWalksAverages) {
  const std::vector<StepSpan> spans = {{10, 20}, {40, 20}, {100, 5}};
  const Eigen::MatrixXd d = bias_drift_shape(spans, 10);
  std::mt19937_64 rng(5);
  std::normal_distribution<double> normal;
  constexpr double dt = 0.05;
  constexpr int kRuns = 20000;
  Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
  for (int run = 0; run < kRuns; ++run) {
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    double w = 0;
    for (int n = 0; n * dt < 105 - 10; ++n) {
      // The walk at the middle of each interval: half an interval from t₀ to the first.
      const double t = 10 + (n + 0.5) * dt;
      w += std::sqrt(dt) * normal(rng) * (n == 0 ? std::sqrt(0.5) : 1.0);
      for (size_t i = 0; i < spans.size(); ++i)
        if (t >= spans[i].start_s && t < spans[i].start_s + spans[i].duration_s)
          mean[static_cast<Eigen::Index>(i)] += w * dt / spans[i].duration_s;
    }
    sum += mean * mean.transpose();
  }
  const Eigen::Matrix3d mc = sum / kRuns;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      EXPECT_NEAR(mc(i, j), d(i, j), 0.03 * d(i, i) + 0.05) << i << "," << j;
  EXPECT_NEAR(d(0, 0), 20.0 / 3, 1e-12);  // a third of the span from t₀
  EXPECT_NEAR(d(1, 0), 10.0, 1e-12);      // the earlier step's midpoint
  EXPECT_NEAR(d(2, 2), 90 + 5.0 / 3, 1e-12);
  // The row of a step taken after the others is the shape's last row.
  const Eigen::VectorXd row = bias_drift_row({spans[0], spans[1]}, spans[2], 10);
  EXPECT_LT((row - d.row(2).transpose()).norm(), 1e-12);
}

}  // namespace
}  // namespace gyrocal
