// Overlapping Allan deviation of a rate signal, with confidence intervals, and the IEEE 952
// noise terms read from it.
//
// Rate samples y_i (°/s) at interval τ0 integrate to the angle x_k = τ0·Σ_{i<k} y_i, N = n + 1
// points. For a cluster of m samples, τ = m·τ0 and
//
//   σ²(τ) = Σ_{k=0}^{N−2m−1} (x_{k+2m} − 2·x_{k+m} + x_k)² / (2·τ²·(N − 2m))
//
// (NIST SP 1065 eq. 14, the overlapping estimator). The equivalent degrees of freedom follow
// SP 1065 §5.2 for the noise type that the local slope of the curve shows (white PM, white FM,
// flicker FM, random-walk FM), and the 68.3 % interval is σ²·edf/χ²_{edf} at the 84.1 % and
// 15.9 % quantiles.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/result.hpp"

namespace gyrocal {

enum class TauSpacing { kOctave, kDecade, kAll };

// Cluster sizes m for n rate samples: powers of two, 1-2-5 per decade, or every m, up to
// the largest with at least two non-overlapping clusters (m ≤ (n − 1) / 2).
std::vector<int64_t> cluster_sizes(int64_t n_samples, TauSpacing spacing);

struct AllanPoint {
  double tau_s = 0;
  int64_t m = 0;
  double adev = 0;
  double ci_low = 0, ci_high = 0;  // 68.3 % interval
  double edf = 0;
  int64_t n = 0;  // terms in the sum, N − 2m
};

// `rate` in any unit; results in the same unit. m values beyond the data are skipped.
std::vector<AllanPoint> overlapping_allan_deviation(std::span<const double> rate, double rate_hz,
                                                    const std::vector<int64_t>& cluster_sizes);

// The same from the running sums S_k = Σ_{i<k} (y_i − c), k = 0..n, for any constant c: the
// angle in units of the sample interval. τ0 cancels (σ² = Σ(S_{k+2m} − 2S_{k+m} + S_k)² /
// (2m²(N − 2m))), so a long record can be summed as it is read, without keeping the rates.
std::vector<AllanPoint> overlapping_allan_deviation_of_sums(
    std::span<const double> sums, double rate_hz, const std::vector<int64_t>& cluster_sizes);

// IEEE Std 952 terms: σ²(τ) = 3Q²/τ² + N²/τ + (2 ln2/π)·B² + K²·τ/3 + R²·τ²/2.
struct NoiseTerms {
  double quantization = 0, quantization_std = 0;          // Q, rate unit · s
  double white = 0, white_std = 0;                        // N, rate unit · √s (= /√Hz)
  double bias_instability = 0, bias_instability_std = 0;  // B, rate unit
  double rate_random_walk = 0, rate_random_walk_std = 0;  // K, rate unit / √s
  double rate_ramp = 0, rate_ramp_std = 0;                // R, rate unit / s
  // Where the curve's log-log slope matches a term: −1 (Q), −1/2 (N), 0 (B), +1/2 (K), +1 (R).
  struct Slope {
    double tau_s;
    double slope;
    std::string term;
  };
  std::vector<Slope> slopes;
  std::string message;
};

struct AxisNoise {
  std::vector<AllanPoint> curve;
  std::optional<NoiseTerms> terms;  // empty when the curve is too short to fit
  std::string terms_note;           // why, then
};

// The Allan curve (from running sums, as above) and the noise terms of one axis.
AxisNoise analyse_axis_noise(std::span<const double> sums, double rate_hz,
                             const std::vector<int64_t>& sizes);

// Weighted fit of the five terms to the curve, in log σ² with weights edf/2, amplitudes
// bounded to be non-negative (NLopt). Uncertainties from the inverse Hessian.
Result<NoiseTerms> fit_noise_terms(const std::vector<AllanPoint>& curve);

}  // namespace gyrocal
