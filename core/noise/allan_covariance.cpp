#include "core/noise/allan_covariance.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <vector>

namespace gyrocal {

namespace {

constexpr std::array<double, 3> kTap = {1, -2, 1};  // a second difference at 0, m, 2m

// The sums' generalised covariance G(h) but for the quantization's spike at h = 0.
struct Generalised {
  double white = 0, flicker = 0, walk = 0;
  double operator()(double h) const {
    const double x = std::abs(h);
    double g = -0.5 * white * x + walk * x * x * x;
    if (flicker > 0 && x > 0) g += flicker * x * x * std::log(x);
    return g;
  }
};

// Two points' second differences (cluster sizes m_i, m_j; n_i, n_j of them) and what their
// covariance R(d) at lag d = k − l is made of.
struct PointPair {
  Generalised g;
  double spike = 0;    // the quantization's (Q/τ0)²
  double ramp_dd = 0;  // D_i·D_j, the ramp's shifts of the two Δ
  double mi = 0, mj = 0, ni = 0, nj = 0;

  double r(double d) const {
    double s = 0;
    for (int p = 0; p < 3; ++p)
      for (int q = 0; q < 3; ++q) s += kTap[p] * kTap[q] * g(d + p * mi - q * mj);
    return s;
  }
  // The pairs (k, l), 0 ≤ k < n_i, 0 ≤ l < n_j, with k − l = d.
  double count(double d) const { return std::max(0.0, std::min(nj, ni - d) - std::max(0.0, -d)); }
  // What lag d adds to Σ_k Σ_l Cov(Δ_k², Δ'_l²), the spike left out.
  double term(double d) const {
    const double rd = r(d);
    return count(d) * (2 * rd * rd + 4 * ramp_dd * rd);
  }
};

// Σ_{d=a}^{b−1} f(d) for f smooth on [a, b]: summed when short; else integrated by
// Gauss–Legendre on panels, with the Euler–Maclaurin end terms (f's ends and slopes, taken
// one-sided, inside the stretch).
template <typename F>
double sum_over(const F& f, double a, double b) {
  if (b - a <= 512) {
    double s = 0;
    for (double d = a; d < b; ++d) s += f(d);
    return s;
  }
  static constexpr std::array<double, 5> kNode = {0, -0.5384693101056831, 0.5384693101056831,
                                                  -0.9061798459386640, 0.9061798459386640};
  static constexpr std::array<double, 5> kWeight = {0.5688888888888889, 0.4786286704993665,
                                                    0.4786286704993665, 0.2369268850561891,
                                                    0.2369268850561891};
  constexpr int kPanels = 16;
  const double width = (b - a) / kPanels;
  double integral = 0;
  for (int panel = 0; panel < kPanels; ++panel) {
    const double mid = a + (panel + 0.5) * width;
    for (size_t k = 0; k < kNode.size(); ++k)
      integral += kWeight[k] * f(mid + 0.5 * width * kNode[k]);
  }
  integral *= 0.5 * width;
  const double fa = f(a), fb = f(b);
  const double slope_a = (-3 * fa + 4 * f(a + 1) - f(a + 2)) / 2;
  const double slope_b = (3 * fb - 4 * f(b - 1) + f(b - 2)) / 2;
  return integral + (fa - fb) / 2 + (slope_b - slope_a) / 12;
}

// Σ_k Σ_l Cov(Δ_k², Δ'_l²) for one pair of points.
double covariance_sum(const PointPair& pair) {
  const double mi = pair.mi, mj = pair.mj;
  // R vanishes outside (−2m_i, 2m_j) but for the flicker's tail, which falls as 1/d².
  const double tail = pair.g.flicker > 0 ? 16 * (mi + mj) : 0;
  const double lo = std::max(1 - pair.nj, -2 * mi - tail);
  const double hi = std::min(pair.ni - 1, 2 * mj + tail);
  if (hi < lo) return 0;
  // Where one of the nine arguments crosses 0 and where the count bends: R and c(d) are smooth
  // between.
  std::vector<double> cuts = {lo, hi + 1, 0, pair.ni - pair.nj};
  for (int p = 0; p < 3; ++p)
    for (int q = 0; q < 3; ++q) cuts.push_back(q * mj - p * mi);
  std::sort(cuts.begin(), cuts.end());
  cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());
  double sum = 0;
  // Outside the support only the flicker's tail is left: the other terms cancel exactly, and
  // their large parts would only add round-off.
  PointPair tail_only = pair;
  tail_only.g.white = tail_only.g.walk = 0;
  for (size_t c = 0; c + 1 < cuts.size(); ++c) {
    const double a = std::max(cuts[c], lo), b = std::min(cuts[c + 1], hi + 1);
    if (b <= a) continue;
    const bool inside = a >= -2 * mi && b <= 2 * mj + 1;
    const PointPair& part = inside ? pair : tail_only;
    sum += sum_over([&part](double d) { return part.term(d); }, a, b);
  }
  // The quantization's spikes, where an argument is exactly 0: R there has spike·a_p·b_q more.
  if (pair.spike > 0) {
    std::vector<std::pair<double, double>> spikes;  // (d, R's spike part)
    for (int p = 0; p < 3; ++p)
      for (int q = 0; q < 3; ++q) {
        const double d = q * mj - p * mi;
        auto it =
            std::find_if(spikes.begin(), spikes.end(), [d](const auto& s) { return s.first == d; });
        if (it == spikes.end()) it = spikes.insert(spikes.end(), {d, 0.0});
        it->second += pair.spike * kTap[p] * kTap[q];
      }
    for (const auto& [d, rq] : spikes) {
      const double rs = pair.r(d);
      sum += pair.count(d) * (2 * (2 * rs * rq + rq * rq) + 4 * pair.ramp_dd * rq);
    }
  }
  return sum;
}

}  // namespace

AllanCovariance allan_variance_covariance(const NoiseAmplitudes& a, double rate_hz, int64_t samples,
                                          std::span<const int64_t> m) {
  const double tau0 = 1 / rate_hz;
  Generalised g;
  g.white = a.white * a.white / tau0;
  g.flicker = a.bias_instability * a.bias_instability / (2 * std::numbers::pi);
  g.walk = a.rate_random_walk * a.rate_random_walk * tau0 / 12;
  const double spike = std::pow(a.quantization / tau0, 2);
  const auto count = static_cast<Eigen::Index>(m.size());
  AllanCovariance out;
  out.avar.resize(count);
  out.covariance.resize(count, count);
  std::vector<double> shift(m.size()), terms(m.size());  // the ramp's D, the n of each point
  for (size_t i = 0; i < m.size(); ++i) {
    const auto mi = static_cast<double>(m[i]);
    shift[i] = a.rate_ramp * tau0 * mi * mi;
    terms[i] = static_cast<double>(samples + 1 - 2 * m[i]);
    PointPair self{g, spike, 0, mi, mi, terms[i], terms[i]};
    out.avar[static_cast<Eigen::Index>(i)] =
        (self.r(0) + 6 * spike + shift[i] * shift[i]) / (2 * mi * mi);
  }
  for (size_t i = 0; i < m.size(); ++i)
    for (size_t j = i; j < m.size(); ++j) {
      const auto mi = static_cast<double>(m[i]), mj = static_cast<double>(m[j]);
      const PointPair pair{g, spike, shift[i] * shift[j], mi, mj, terms[i], terms[j]};
      const double c = covariance_sum(pair) / (4 * mi * mi * mj * mj * terms[i] * terms[j]);
      out.covariance(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = c;
      out.covariance(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(i)) = c;
    }
  return out;
}

}  // namespace gyrocal
