// The IEEE Std 952 noise terms' amplitudes, as the noise fit reports them and the covariance of
// an Allan curve takes them.
#pragma once

namespace gyrocal {

// IEEE Std 952 amplitudes, rate unit °/s: σ²(τ) = 3Q²/τ² + N²/τ + (2 ln2/π)B² + K²τ/3 + R²τ²/2.
struct NoiseAmplitudes {
  double quantization = 0;      // Q, ° (white angle noise of std Q)
  double white = 0;             // N, °/√s (white rate noise, N/√τ0 per sample)
  double bias_instability = 0;  // B, °/s (flicker rate noise)
  double rate_random_walk = 0;  // K, °/s/√s
  double rate_ramp = 0;         // R, °/s²
};

}  // namespace gyrocal
