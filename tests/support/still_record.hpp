// Records of a gyro lying still with the IEEE Std 952 noise terms, for the Monte Carlo tests of
// the Allan deviation, its covariance and the noise fit: the running sums S_k = Σ_{i<k} y_i
// that overlapping_allan_deviation_of_sums reads.
#pragma once

#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include "core/base/random.hpp"
#include "core/noise/noise_amplitudes.hpp"

namespace gyrocal::testing {

// The model's Allan variance at τ.
inline double model_allan_variance(const NoiseAmplitudes& a, double tau) {
  const double q = a.quantization, n = a.white, b = a.bias_instability, k = a.rate_random_walk,
               r = a.rate_ramp;
  return 3 * q * q / (tau * tau) + n * n / tau + 2 * std::numbers::ln2 / std::numbers::pi * b * b +
         k * k * tau / 3 + r * r * tau * tau / 2;
}

// n rate samples at rate_hz as n + 1 running sums, from `seed`. Flicker noise is a sum of
// Ornstein–Uhlenbeck processes with time constants two per decade from τ0 to ten times the
// record: its PSD follows 1/f within ±0.3 dB over that band (h₋₁ = B²/π, each process of
// variance h₋₁·ln √10), and its Allan deviation the model's from τ = 8τ0 on (below, the band
// is cut short: a few percent low at τ0).
inline std::vector<double> simulate_still_record_sums(const NoiseAmplitudes& a, int64_t n,
                                                      double rate_hz, uint64_t seed) {
  Random rng(seed);
  auto normal = [&rng] { return rng.normal(); };
  const double tau0 = 1 / rate_hz;
  const double white_std = a.white / std::sqrt(tau0);
  const double walk_std = a.rate_random_walk * std::sqrt(tau0);

  struct Relaxation {
    double phi, drive, x;
  };
  std::vector<Relaxation> flicker;
  if (a.bias_instability > 0) {
    const double ratio = std::sqrt(10.0);
    const double variance =
        a.bias_instability * a.bias_instability / std::numbers::pi * std::log(ratio);
    const double longest = 10 * static_cast<double>(n) * tau0;
    for (double tc = tau0; tc < longest; tc *= ratio) {
      const double phi = std::exp(-tau0 / tc);
      flicker.push_back(
          {phi, std::sqrt(variance * (1 - phi * phi)), std::sqrt(variance) * normal()});
    }
  }

  std::vector<double> sums(static_cast<size_t>(n) + 1);
  sums[0] = 0;
  double walk = 0, angle_noise_before = a.quantization * normal();
  for (int64_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) * tau0;
    double y = a.rate_ramp * (t + tau0 / 2);
    if (white_std > 0) y += white_std * normal();
    if (walk_std > 0) {
      // The walk averaged over the sample interval, as a rate sensor integrates it: the mean
      // of a Brownian path over [t, t + τ0] is its start, half its increment, and an
      // independent part of 1/12 the increment's variance. Sampled instead, σ²(τ0) is 1.5×.
      const double increment = walk_std * normal();
      y += walk + increment / 2 + walk_std * std::sqrt(1.0 / 12) * normal();
      walk += increment;
    }
    for (Relaxation& f : flicker) {
      y += f.x;
      f.x = f.phi * f.x + f.drive * normal();
    }
    if (a.quantization > 0) {
      // White angle noise: the rate is its difference over one sample.
      const double angle_noise = a.quantization * normal();
      y += (angle_noise - angle_noise_before) / tau0;
      angle_noise_before = angle_noise;
    }
    sums[static_cast<size_t>(i) + 1] = sums[static_cast<size_t>(i)] + y;
  }
  return sums;
}

}  // namespace gyrocal::testing
