// Records of a gyro lying still with the IEEE Std 952 noise terms, for the noise fit's
// parametric bootstrap and for Monte Carlo tests: the running sums S_k = Σ_{i<k} y_i that
// overlapping_allan_deviation_of_sums reads.
#pragma once

#include <cstdint>
#include <vector>

namespace gyrocal {

// IEEE Std 952 amplitudes, rate unit °/s: σ²(τ) = 3Q²/τ² + N²/τ + (2 ln2/π)B² + K²τ/3 + R²τ²/2.
struct NoiseAmplitudes {
  double quantization = 0;      // Q, ° (white angle noise of std Q)
  double white = 0;             // N, °/√s (white rate noise, N/√τ0 per sample)
  double bias_instability = 0;  // B, °/s (flicker rate noise)
  double rate_random_walk = 0;  // K, °/s/√s
  double rate_ramp = 0;         // R, °/s²
};

// The model's Allan variance at τ.
double model_allan_variance(const NoiseAmplitudes& a, double tau_s);

// n rate samples at rate_hz as n + 1 running sums, from `seed`. Flicker noise is a sum of
// Ornstein–Uhlenbeck processes with time constants two per decade from τ0 to ten times the
// record: its PSD follows 1/f within ±0.3 dB over that band (h₋₁ = B²/π, each process of
// variance h₋₁·ln √10), and its Allan deviation the model's from τ = 8τ0 on (below, the band
// is cut short: a few percent low at τ0).
std::vector<double> simulate_still_record_sums(const NoiseAmplitudes& a, int64_t n, double rate_hz,
                                               uint64_t seed);

}  // namespace gyrocal
