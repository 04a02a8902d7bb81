// The overlapping Allan deviation of 1 h at 1 kHz on three axes (10.8 M values), octave taus,
// data in memory: the target is under 0.3 s on one core.
#include <benchmark/benchmark.h>

#include "core/allan.hpp"
#include "io/random.hpp"

namespace gyrocal {
namespace {

void BM_AllanOctaveThreeAxes(benchmark::State& state) {
  const size_t n = 3600 * 1000;
  std::vector<double> y[3];
  Random rng(1);
  for (auto& axis : y) {
    axis.resize(n);
    for (double& v : axis) v = 0.1 * rng.normal();
  }
  const auto sizes = cluster_sizes(static_cast<int64_t>(n), TauSpacing::kOctave);
  for (auto _ : state)
    for (const auto& axis : y) {
      const auto curve = overlapping_allan_deviation(axis, 1000.0, sizes);
      benchmark::DoNotOptimize(fit_noise_terms(curve));
    }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(3 * n));
}
BENCHMARK(BM_AllanOctaveThreeAxes)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace gyrocal
