// The live checks' cost per sample at every sample rate a MEMS gyro runs at, 50 Hz to 32 kHz:
// one minute of a rotating step through the step monitor (settling, rpm windows, both bands of
// the spectrum, the resolution lattice) and the capture statistics, samples precomputed. The
// figure to read is ns per sample (1/items_per_second): it must not grow with the rate.
#include <benchmark/benchmark.h>

#include "core/base/random.hpp"
#include "core/checks/capture_stats.hpp"
#include "core/checks/step_monitor.hpp"
#include "core/model/geometry.hpp"

namespace gyrocal {
namespace {

void BM_LiveChecks(benchmark::State& state) {
  const double rate_hz = static_cast<double>(state.range(0));
  Plan plan = default_plan();
  Step& step = plan.steps[1];
  step.duration_s = 60;
  const auto n = static_cast<size_t>(step.duration_s * rate_hz);
  // Noise of 0.03 °/s/√Hz at this rate, about −200 °/s.
  std::vector<Sample> samples(n);
  Random rng(1);
  const double sigma = 0.03 * std::sqrt(rate_hz / 2);
  for (size_t i = 0; i < n; ++i) {
    samples[i].t_s = static_cast<double>(i) / rate_hz;
    samples[i].gyro_dps =
        -200.0 * up_axis(step) + sigma * Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal());
    samples[i].accel_g = up_axis(step);
  }
  std::vector<Sample> released;
  for (auto _ : state) {
    StepMonitor monitor(plan, step, rate_hz);
    CaptureStats stats({rate_hz}, {true, false, false});
    for (const Sample& s : samples) {
      if (monitor.add(s, released)) stats.add(s);
      for (const Sample& r : released) stats.add(r);
      released.clear();
    }
    benchmark::DoNotOptimize(monitor.checks(stats.summary(), {-200, 0.01, RateSource::kNominal}));
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(n));
}
BENCHMARK(BM_LiveChecks)
    ->ArgName("rate_hz")
    ->Arg(50)
    ->Arg(400)
    ->Arg(1000)
    ->Arg(6664)
    ->Arg(20000)
    ->Arg(32000)
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace gyrocal
