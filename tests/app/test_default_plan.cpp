// Trustworthy by default: the default plan on the simulated default bench, over many seeds,
// ends trustworthy with every parameter within the plan's tolerance; the seed's nine steps by
// name do not, and say that the biases are why.
#include <gtest/gtest.h>

#include <string>

#include "app/procedure/procedure.hpp"
#include "tests/support/test_support.hpp"

namespace gyrocal {
namespace {

#if GYROCAL_SANITIZED
constexpr int kRuns = 20;
#else
constexpr int kRuns = 100;
#endif

// One whole procedure on the simulator's default bench: every step captured, then the fit.
Result<FitReport> run_on_sim(const testing::TempDir& dir, const std::string& plan, int seed) {
  std::string name = "s";  // appended, not concatenated: GCC 12's -Wrestrict misfires
  name += std::to_string(seed);
  ProcedureOptions options;
  options.session_dir = dir / name;
  options.plan = plan;
  options.source = "sim,seed=" + std::to_string(seed);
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
  // beyond suspect_sigma in 2-6 % of runs, more than a normal z would give (the bias's wander
  // between steps and the angles' intervals, not yet in the model; the seed's plan shows the
  // same). Precision never fails here.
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

}  // namespace
}  // namespace gyrocal
