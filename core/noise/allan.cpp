#include "core/noise/allan.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/base/distributions.hpp"

namespace gyrocal {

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
  // Σ (x_{k+2m} − 2x_{k+m} + x_k)² for every m. Small clusters are summed together, block by
  // block, so that each block of x is read from memory once and re-read from cache for every
  // m; large clusters stream through x on their own.
  constexpr int64_t kBlock = 16384, kSmall = 8192;
  std::vector<int64_t> valid;
  for (int64_t m : sizes)
    if (m >= 1 && 2 * m < n_phase) valid.push_back(m);
  std::vector<double> sum(valid.size(), 0.0);
  const double* data = x.data();
  auto accumulate = [data](int64_t m, int64_t from, int64_t to) {
    const double* a = data;
    const double* b = data + m;
    const double* c = data + 2 * m;
    double s0 = 0, s1 = 0;  // two chains: the additions need not wait on each other
    int64_t k = from;
    for (; k + 1 < to; k += 2) {
      const double d0 = c[k] - 2 * b[k] + a[k];
      const double d1 = c[k + 1] - 2 * b[k + 1] + a[k + 1];
      s0 += d0 * d0;
      s1 += d1 * d1;
    }
    if (k < to) {
      const double d = c[k] - 2 * b[k] + a[k];
      s0 += d * d;
    }
    return s0 + s1;
  };
  for (int64_t k0 = 0; k0 < n_phase; k0 += kBlock)
    for (size_t i = 0; i < valid.size(); ++i) {
      const int64_t m = valid[i];
      if (m > kSmall) continue;
      const int64_t terms = n_phase - 2 * m;
      if (k0 < terms) sum[i] += accumulate(m, k0, std::min(k0 + kBlock, terms));
    }
  for (size_t i = 0; i < valid.size(); ++i)
    if (valid[i] > kSmall) sum[i] = accumulate(valid[i], 0, n_phase - 2 * valid[i]);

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
