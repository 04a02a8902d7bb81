// Fit time on the seed's nine steps: the closed form (with leave-one-out and the suspect
// search, as `gyrocal fit` runs it) and the NLopt refinement from the seed's θ0.
#include <benchmark/benchmark.h>

#include "core/fit/fit.hpp"
#include "core/model/geometry.hpp"
#include "core/model/plan.hpp"

namespace gyrocal {
namespace {

std::vector<FitObservation> nine_steps() {
  const CalibrationParams truth{{0.990, 0.967, 0.987},
                                {0.0061, -0.0125, 0.0033, 0.0052, -0.0078, 0.0021},
                                {0.0227, -0.0218, 0.0543}};
  const Plan plan = seed_plan();
  std::vector<FitObservation> obs;
  double wiggle = 0.01;
  for (const Step& step : plan.steps) {
    FitObservation o;
    o.step_id = step.id;
    o.up = up_axis(step);
    o.rate_about_up_dps = nominal_rate_about_up_dps(plan, step);
    o.sem_dps = Eigen::Vector3d::Constant(0.01);
    o.mean_dps =
        apply_model(truth, o.true_rate_dps()) + Eigen::Vector3d(wiggle, -wiggle, 0.5 * wiggle);
    wiggle = -wiggle * 1.3;
    obs.push_back(o);
  }
  return obs;
}

void BM_FitLinear(benchmark::State& state) {
  const auto obs = nine_steps();
  for (auto _ : state) benchmark::DoNotOptimize(fit_calibration(obs));
}
BENCHMARK(BM_FitLinear)->Unit(benchmark::kMicrosecond);

void BM_FitNloptFromSeed(benchmark::State& state) {
  const auto obs = nine_steps();
  FitOptions options;
  options.method = FitMethod::kNlopt;
  options.nlopt_seed_identity = true;
  for (auto _ : state) benchmark::DoNotOptimize(fit_calibration(obs, options));
}
BENCHMARK(BM_FitNloptFromSeed)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace gyrocal
