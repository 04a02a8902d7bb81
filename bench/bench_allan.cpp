// The overlapping Allan deviation of 1 h at 1 kHz on three axes (10.8 M values), octave taus,
// data in memory: the target is under 0.3 s on one core. And the noise terms of one such axis,
// whose bootstrap draws 32 records of 2^16 samples twice.
#include <benchmark/benchmark.h>

#include "core/base/random.hpp"
#include "core/noise/noise_terms.hpp"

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
      benchmark::DoNotOptimize(overlapping_allan_deviation(axis, 1000.0, sizes));
    }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(3 * n));
}
BENCHMARK(BM_AllanOctaveThreeAxes)->Unit(benchmark::kMillisecond);

void BM_NoiseTermsOneLongAxis(benchmark::State& state) {
  const size_t n = 3600 * 1000;
  std::vector<double> y(n);
  Random rng(2);
  double walk = 0;
  for (double& v : y) v = 0.1 * rng.normal() + (walk += 1e-5 * rng.normal());
  const auto curve = overlapping_allan_deviation(
      y, 1000.0, cluster_sizes(static_cast<int64_t>(n), TauSpacing::kOctave));
  for (auto _ : state) benchmark::DoNotOptimize(fit_noise_terms(curve));
}
BENCHMARK(BM_NoiseTermsOneLongAxis)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace gyrocal
