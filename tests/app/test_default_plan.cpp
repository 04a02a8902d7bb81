// Trustworthy by default: the default plan on the simulated default bench, over many seeds,
// ends trustworthy with every parameter within the plan's tolerance; the seed's nine steps by
// name do not, and say that the biases are why.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <ostream>
#include <string>
#include <vector>

#include "app/procedure/procedure.hpp"
#include "io/sources/sim_config.hpp"
#include "tests/support/monte_carlo.hpp"
#include "tests/support/smoke_set.hpp"
#include "tests/support/test_support.hpp"

namespace gyrocal {
namespace {

constexpr int kRuns = testing::runs_for_build(100, 4);

// One whole procedure on the simulator's default bench: every step captured, then the fit.
Result<FitReport> run_on_sim(const testing::TempDir& dir, const std::string& plan, int seed,
                             const std::string& bench = "") {
  std::string name = "s";  // appended, not concatenated: GCC 12's -Wrestrict misfires
  name += std::to_string(seed);
  if (!bench.empty()) name += "-" + std::to_string(std::hash<std::string>{}(bench));
  ProcedureOptions options;
  options.session_dir = dir / name;
  options.plan = plan;
  options.source = "sim,seed=" + std::to_string(seed) + bench;
  auto procedure = Procedure::open(options);
  if (!procedure) return procedure.error();
  for (const size_t i : procedure->steps_to_capture()) {
    auto record = procedure->capture(i);
    if (!record) return record.error();
  }
  return procedure->fit();
}

TEST(DefaultPlan, IsTrustworthyWithEveryParameterWithinToleranceOverSeeds) {
  testing::TempDir dir;
  int trustworthy = 0;
  for (int seed = 2001; seed < 2001 + kRuns; ++seed) {
    auto fit = run_on_sim(dir, "default", seed);
    ASSERT_TRUE(fit.ok()) << fit.error().message;
    for (const GroupPrecision& g : fit->verdict.precision)
      EXPECT_TRUE(g.ok) << "seed " << seed << ": " << plural_name(g.group) << " ±" << g.worst_std
                        << " > " << g.tolerance;
    EXPECT_TRUE(fit->verdict.precise) << "seed " << seed;
    trustworthy += fit->verdict.status == VerdictStatus::kTrustworthy;
  }
  // Consistency condemns some correct fits: p_value_min's 0.1 %, and leave-one-out residuals
  // beyond suspect_sigma in a few % of runs, more than a normal z would give (the seed's plan
  // shows the same). Precision never fails.
  EXPECT_GE(trustworthy, kRuns - std::max(1, 8 * kRuns / 100)) << trustworthy << " of " << kRuns;
}

TEST(DefaultPlan, TheSeedPlanByNameIsNotTrustworthyAndTheReasonNamesTheBiases) {
  testing::TempDir dir;
  for (int seed = 2001; seed < 2004; ++seed) {
    auto fit = run_on_sim(dir, "seed", seed);
    ASSERT_TRUE(fit.ok()) << fit.error().message;
    EXPECT_EQ(fit->verdict.status, VerdictStatus::kNotTrustworthy);
    EXPECT_TRUE(fit->verdict.consistent) << "the model fits: the biases are merely imprecise";
    EXPECT_FALSE(fit->verdict.precise);
    const GroupPrecision& bias = fit->verdict.precision[2];
    EXPECT_FALSE(bias.ok);
    EXPECT_GT(bias.worst_std, 0.1);
    std::string reasons;
    for (const std::string& r : fit->verdict.reasons) reasons += r + "\n";
    EXPECT_NE(reasons.find("biases beyond their tolerance: bias bx ±"), std::string::npos)
        << reasons;
    EXPECT_NE(reasons.find("add a static step (20 s, the platter stopped)"), std::string::npos)
        << reasons;
    EXPECT_NE(reasons.find("fit.accept_weak = [\"bias\"]"), std::string::npos) << reasons;
  }
}

// The simulator's gyro wanders as a random walk across the whole bench (2e-4 °/s/√s, the
// plan's figure): with it in the model, the 95 % intervals cover the truth 95 % of the time
// per group, and the p-values are uniform, with a precise fixture, the default one and a
// crooked one (0.3°), each a test of its own so that they run side by side. Without the walk the
// biases covered 87 % and, at placement 0, 22 % of p-values fell below 0.1; with Gaussian tilts in
// the p-value's bootstrap, the crooked fixture's p-values leaned high (core/fit/tilt_draw.hpp);
// with χ² at σ_p² bounded at 0, the precise fixture's leaned high (core/fit/variance_component.hpp,
// Bound); with the speed ripple's leak left in the plain means over windows of no whole number of
// its periods (the static window before each rotating step makes them 0.5 s short of one), the
// p-values leaned low (core/checks/line_free_mean.hpp). One fixture of the bias walk's Monte Carlo:
// the bench's placement error, and the band its 200 runs' coverage must fall in.
struct BiasWalkFixture {
  const char* name;
  const char* bench;  // appended to the sim source
  double coverage_low, coverage_high;
};

void PrintTo(const BiasWalkFixture& fixture, std::ostream* out) {
  *out << fixture.name;
}

class BiasWalk : public ::testing::TestWithParam<BiasWalkFixture> {};

TEST_P(BiasWalk, IntervalsCoverAndPValuesAreUniform) {
  if (testing::kSanitized) GTEST_SKIP() << "a Monte Carlo of 200 whole runs: release builds only";
  const BiasWalkFixture& fixture = GetParam();
  constexpr int kCoverageRuns = 200;
  testing::TempDir dir;
  const ParamVector truth = SimConfig{}.truth.to_vector();
  std::array<int, 3> covered{}, counted{};
  std::vector<double> p_values;
  for (int seed = 5001; seed < 5001 + kCoverageRuns; ++seed) {
    auto fit = run_on_sim(dir, "default", seed, fixture.bench);
    ASSERT_TRUE(fit.ok()) << fit.error().message;
    ASSERT_TRUE(fit->bias_drift.modelled);
    for (int k = 0; k < kParamCount; ++k) {
      const auto g = static_cast<size_t>(param_block(k));
      ++counted[g];
      covered[g] += std::abs(fit->params.to_vector()[k] - truth[k]) <= fit->ci95[k];
    }
    if (fit->p_value) p_values.push_back(*fit->p_value);
  }
  for (size_t g = 0; g < 3; ++g) {
    const double coverage = static_cast<double>(covered[g]) / counted[g];
    EXPECT_GE(coverage, fixture.coverage_low) << plural_name(kParamBlocks[g]);
    EXPECT_LE(coverage, fixture.coverage_high) << plural_name(kParamBlocks[g]);
  }
  EXPECT_LT(testing::ks_uniform_distance(p_values), testing::ks_critical_1pct(p_values.size()));
}

// 200 runs: a group's coverage has a sampling error of 1–1.5 % (its parameters move together).
// Over 1000 runs (docs/model.md) the default fixture's groups cover 95 ± 1 %; at 0.3°, 400
// runs cover 95.0 ± 0.1 %; at placement 0, 800 runs cover 96.2 / 96.0 / 94.9 %, and 200 runs
// move by ±2 % about that (these: 92.2 % for the biases, the next 200 seeds 94.5 %).
INSTANTIATE_TEST_SUITE_P(
    DefaultPlan, BiasWalk,
    ::testing::Values(BiasWalkFixture{"default", "", 0.93, 0.97},
                      BiasWalkFixture{"precise", ",placement_deg=0", 0.92, 0.98},
                      BiasWalkFixture{"crooked", ",placement_deg=0.3", 0.92, 0.98}),
    [](const auto& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace gyrocal
