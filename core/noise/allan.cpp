#include "core/noise/allan.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/base/distributions.hpp"

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#endif

namespace gyrocal {

namespace {
// Σ_{k=from}^{to−1} (x_{k+2m} − 2x_{k+m} + x_k)² in sixteen chains (k − from mod 16) that need
// not wait on each other, the rest after them, combined in one fixed order: every version gives
// the very same sum, bit for bit, on every CPU. No fused multiply-add, for the same reason.
constexpr int kChains = 16;

double combine(const double (&chain)[kChains], double rest) {
  double half[8];
  for (int j = 0; j < 8; ++j) half[j] = chain[j] + chain[j + 8];
  return ((half[0] + half[4]) + (half[1] + half[5])) + ((half[2] + half[6]) + (half[3] + half[7])) +
         rest;
}

double rest_of(const double* a, const double* b, const double* c, int64_t k, int64_t to) {
  double rest = 0;
  for (; k < to; ++k) {
    const double d = c[k] - 2 * b[k] + a[k];
    rest += d * d;
  }
  return rest;
}

double second_difference_squares_portable(const double* x, int64_t m, int64_t from, int64_t to) {
  const double *a = x, *b = x + m, *c = x + 2 * m;
  double chain[kChains] = {};
  int64_t k = from;
  for (; k + kChains <= to; k += kChains)
    for (int j = 0; j < kChains; ++j) {
      const double d = c[k + j] - 2 * b[k + j] + a[k + j];
      chain[j] += d * d;
    }
  return combine(chain, rest_of(a, b, c, k, to));
}

#if defined(__x86_64__) && defined(__GNUC__)
// The loops written out: a lambda would not inherit the target.
// Chains 4j to 4j + 3 in register j.
__attribute__((target("avx2"))) double second_difference_squares_avx2(const double* x, int64_t m,
                                                                      int64_t from, int64_t to) {
  const double *a = x, *b = x + m, *c = x + 2 * m;
  __m256d r[4] = {_mm256_setzero_pd(), _mm256_setzero_pd(), _mm256_setzero_pd(),
                  _mm256_setzero_pd()};
  const __m256d two = _mm256_set1_pd(2.0);
  int64_t k = from;
  for (; k + kChains <= to; k += kChains)
    for (int j = 0; j < 4; ++j) {
      const int64_t i = k + 4 * j;
      const __m256d d = _mm256_add_pd(
          _mm256_sub_pd(_mm256_loadu_pd(c + i), _mm256_mul_pd(two, _mm256_loadu_pd(b + i))),
          _mm256_loadu_pd(a + i));
      r[j] = _mm256_add_pd(r[j], _mm256_mul_pd(d, d));
    }
  double chain[kChains];
  for (int j = 0; j < 4; ++j) _mm256_storeu_pd(chain + 4 * j, r[j]);
  return combine(chain, rest_of(a, b, c, k, to));
}

// Chains 8j to 8j + 7 in register j.
__attribute__((target("avx512f"))) double second_difference_squares_avx512(const double* x,
                                                                           int64_t m, int64_t from,
                                                                           int64_t to) {
  const double *a = x, *b = x + m, *c = x + 2 * m;
  __m512d r[2] = {_mm512_setzero_pd(), _mm512_setzero_pd()};
  const __m512d two = _mm512_set1_pd(2.0);
  int64_t k = from;
  for (; k + kChains <= to; k += kChains)
    for (int j = 0; j < 2; ++j) {
      const int64_t i = k + 8 * j;
      const __m512d d = _mm512_add_pd(
          _mm512_sub_pd(_mm512_loadu_pd(c + i), _mm512_mul_pd(two, _mm512_loadu_pd(b + i))),
          _mm512_loadu_pd(a + i));
      r[j] = _mm512_add_pd(r[j], _mm512_mul_pd(d, d));
    }
  double chain[kChains];
  for (int j = 0; j < 2; ++j) _mm512_storeu_pd(chain + 8 * j, r[j]);
  return combine(chain, rest_of(a, b, c, k, to));
}
#endif

}  // namespace

std::vector<SecondDifferenceSum> second_difference_sums() {
  std::vector<SecondDifferenceSum> all = {{"portable", second_difference_squares_portable}};
#if defined(__x86_64__) && defined(__GNUC__)
  if (__builtin_cpu_supports("avx2")) all.push_back({"avx2", second_difference_squares_avx2});
  if (__builtin_cpu_supports("avx512f"))
    all.push_back({"avx512f", second_difference_squares_avx512});
#endif
  return all;
}

std::vector<int64_t> cluster_sizes(int64_t n, TauSpacing spacing) {
  std::vector<int64_t> m;
  const int64_t max_m = (n - 1) / 2;  // at least two terms in the sum: N + 1 − 2m ≥ 2
  switch (spacing) {
    case TauSpacing::kOctave:
      for (int64_t k = 1; k <= max_m; k *= 2) m.push_back(k);
      break;
    case TauSpacing::kDecade:
      for (int64_t decade = 1; decade <= max_m; decade *= 10)
        for (int64_t f : {1, 2, 5})
          if (f * decade <= max_m) m.push_back(f * decade);
      break;
    case TauSpacing::kAll:
      for (int64_t k = 1; k <= max_m; ++k) m.push_back(k);
      break;
  }
  return m;
}

double overlapping_allan_edf(double n, double m, double mu) {
  double edf;
  if (mu < -1.5) {  // white PM (and flicker PM, treated alike): σ ∝ 1/τ
    edf = (n + 1) * (n - 2 * m) / (2 * (n - m));
  } else if (mu < -0.5) {  // white FM
    edf = (3 * (n - 1) / (2 * m) - 2 * (n - 2) / n) * 4 * m * m / (4 * m * m + 5);
  } else if (mu < 0.5) {  // flicker FM
    edf = m == 1 ? 2 * (n - 2) / (2.3 * n - 4.9) : 5 * n * n / (4 * m * (n + 3 * m));
  } else {  // random-walk FM
    edf = (n - 2) / m * ((n - 1) * (n - 1) - 3 * m * (n - 1) + 4 * m * m) / ((n - 3) * (n - 3));
  }
  return std::clamp(edf, 1.0, n - 2 * m);
}

void assign_confidence_intervals(std::vector<AllanPoint>& curve, int64_t n_phase,
                                 std::span<const double> avar_slopes) {
  for (size_t i = 0; i < curve.size(); ++i)
    curve[i].edf = overlapping_allan_edf(static_cast<double>(n_phase),
                                         static_cast<double>(curve[i].m), avar_slopes[i]);
  for (AllanPoint& p : curve) {
    p.ci_low = p.adev * std::sqrt(p.edf / chi_square_quantile(0.841345, p.edf));
    p.ci_high = p.adev * std::sqrt(p.edf / chi_square_quantile(0.158655, p.edf));
  }
}

std::vector<double> local_avar_slopes(const std::vector<AllanPoint>& curve) {
  std::vector<double> out(curve.size(), -1.0);  // white FM where nothing can be compared
  for (size_t i = 0; i < curve.size(); ++i) {
    // Weighted least squares of ln σ² on ln τ over the points within a factor 4 of τ either
    // side (one octave each side alone is too noisy where few averages remain), each weighted
    // by its number of independent clusters, n/m: the last point, one or two terms, hardly
    // counts.
    double sw = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
    int count = 0;
    for (const AllanPoint& q : curve) {
      if (!(q.adev > 0) || q.tau_s < curve[i].tau_s / 4.001 || q.tau_s > curve[i].tau_s * 4.001)
        continue;
      const double w = static_cast<double>(q.n) / static_cast<double>(q.m);
      const double x = std::log(q.tau_s), y = 2 * std::log(q.adev);
      sw += w;
      sx += w * x;
      sy += w * y;
      sxx += w * x * x;
      sxy += w * x * y;
      ++count;
    }
    const double det = sw * sxx - sx * sx;
    if (count >= 2 && det > 0) out[i] = (sw * sxy - sx * sy) / det;
  }
  return out;
}

std::vector<AllanPoint> overlapping_allan_deviation(std::span<const double> rate, double rate_hz,
                                                    const std::vector<int64_t>& sizes) {
  if (rate.empty()) return {};
  // Less the mean, the sums stay small and no precision is lost in the second differences.
  double mean = 0;
  for (double y : rate) mean += y;
  mean /= static_cast<double>(rate.size());
  std::vector<double> sums(rate.size() + 1);
  sums[0] = 0;
  for (size_t i = 0; i < rate.size(); ++i) sums[i + 1] = sums[i] + (rate[i] - mean);
  return overlapping_allan_deviation_of_sums(sums, rate_hz, sizes);
}

std::vector<AllanPoint> overlapping_allan_deviation_of_sums(std::span<const double> x,
                                                            double rate_hz,
                                                            const std::vector<int64_t>& sizes) {
  std::vector<AllanPoint> out;
  const auto n_phase = static_cast<int64_t>(x.size());
  if (n_phase < 3 || !(rate_hz > 0)) return out;
  const double tau0 = 1.0 / rate_hz;
  // Σ (x_{k+2m} − 2x_{k+m} + x_k)² for every m. The first kBlocked sizes (every octave or
  // decade size) are summed together, block by block, so that each block of x and its copies m
  // and 2m on are read from memory once and re-read from cache for every m; the octaves share
  // those copies (2m is the next size's m). Any further sizes stream through x on their own.
  constexpr int64_t kBlock = 16384;
  constexpr size_t kBlocked = 64;
  std::vector<int64_t> valid;
  for (int64_t m : sizes)
    if (m >= 1 && 2 * m < n_phase) valid.push_back(m);
  std::vector<double> sum(valid.size(), 0.0);
  const double* data = x.data();
  const auto squares = second_difference_sums().back().sum;  // the fastest
  const size_t blocked = std::min(valid.size(), kBlocked);
  for (int64_t k0 = 0; k0 < n_phase; k0 += kBlock)
    for (size_t i = 0; i < blocked; ++i) {
      const int64_t terms = n_phase - 2 * valid[i];
      if (k0 < terms) sum[i] += squares(data, valid[i], k0, std::min(k0 + kBlock, terms));
    }
  for (size_t i = blocked; i < valid.size(); ++i)
    sum[i] = squares(data, valid[i], 0, n_phase - 2 * valid[i]);

  for (size_t i = 0; i < valid.size(); ++i) {
    const int64_t m = valid[i];
    const int64_t terms = n_phase - 2 * m;
    AllanPoint p;
    p.m = m;
    p.tau_s = static_cast<double>(m) * tau0;
    p.n = terms;
    const auto md = static_cast<double>(m);
    p.adev = std::sqrt(sum[i] / (2.0 * md * md * static_cast<double>(terms)));
    out.push_back(p);
  }
  // Confidence intervals from the curve's own local slopes (analyse_axis_noise refines them
  // with the fitted model's).
  assign_confidence_intervals(out, n_phase, local_avar_slopes(out));
  return out;
}

}  // namespace gyrocal
