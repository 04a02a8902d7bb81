// Overlapping Allan deviation of a rate signal, with confidence intervals (the IEEE 952 noise
// terms read from it are core/noise/noise_terms.hpp's).
//
// Rate samples y_i (°/s) at interval τ0 integrate to the angle x_k = τ0·Σ_{i<k} y_i, N = n + 1
// points. For a cluster of m samples, τ = m·τ0 and
//
//   σ²(τ) = Σ_{k=0}^{N−2m−1} (x_{k+2m} − 2·x_{k+m} + x_k)² / (2·τ²·(N − 2m))
//
// (NIST SP 1065 eq. 14, the overlapping estimator). The equivalent degrees of freedom follow
// SP 1065 §5.2 for the noise type that the local slope of the curve shows (white PM, white FM,
// flicker FM, random-walk FM), and the 68.3 % interval is σ²·edf/χ²_{edf} at the 84.1 % and
// 15.9 % quantiles. The noise terms (core/noise/noise_terms.hpp) are fitted to this curve.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "core/base/result.hpp"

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

// What each point is made of, Σ_{k=from}^{to−1} (S_{k+2m} − 2S_{k+m} + S_k)² over the sums S,
// by every version this build and CPU have, the portable one first and the fastest last: all
// give the very same sum, bit for bit (the test holds them to it).
struct SecondDifferenceSum {
  const char* name;
  double (*sum)(const double* sums, int64_t m, int64_t from, int64_t to);
};
std::vector<SecondDifferenceSum> second_difference_sums();

// SP 1065 Table 5 (Howe, Allan & Barnes): the equivalent degrees of freedom of the overlapping
// Allan variance for N phase points and averaging factor m, by the noise type the local AVAR
// slope μ = d ln σ²/d ln τ shows: white PM (μ < −1.5; flicker PM alike), white FM (< −0.5),
// flicker FM (< 0.5), random-walk FM.
double overlapping_allan_edf(double n_phase, double m, double avar_slope);

// The edf and 68.3 % interval of every point, from the AVAR slope at each (one per point).
void assign_confidence_intervals(std::vector<AllanPoint>& curve, int64_t n_phase,
                                 std::span<const double> avar_slopes);

// The curve's own AVAR slope at each point: a least-squares slope over the points within a
// factor 4 of its τ (−1, white FM, where there is nothing to compare).
std::vector<double> local_avar_slopes(const std::vector<AllanPoint>& curve);

}  // namespace gyrocal
