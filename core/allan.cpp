#include "core/allan.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <nlopt.hpp>
#include <numbers>

#include "core/distributions.hpp"

namespace gyrocal {

std::vector<int64_t> cluster_sizes(int64_t n, TauSpacing spacing) {
  std::vector<int64_t> m;
  const int64_t max_m = n / 2;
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

namespace {

// SP 1065 Table 5 (Howe, Allan & Barnes): edf of the overlapping Allan variance for N phase
// points and averaging factor m, by the noise type the local AVAR slope μ shows.
double overlapping_edf(double n, double m, double mu) {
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

}  // namespace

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
  // Confidence intervals, once the local slopes are known.
  for (size_t i = 0; i < out.size(); ++i) {
    const size_t lo = i > 0 ? i - 1 : i, hi = i + 1 < out.size() ? i + 1 : i;
    double mu = -1;  // white FM when there is nothing to compare with
    if (hi != lo && out[lo].adev > 0 && out[hi].adev > 0)
      mu = 2 * std::log(out[hi].adev / out[lo].adev) / std::log(out[hi].tau_s / out[lo].tau_s);
    AllanPoint& p = out[i];
    p.edf = overlapping_edf(static_cast<double>(n_phase), static_cast<double>(p.m), mu);
    p.ci_low = p.adev * std::sqrt(p.edf / chi_square_quantile(0.841345, p.edf));
    p.ci_high = p.adev * std::sqrt(p.edf / chi_square_quantile(0.158655, p.edf));
  }
  return out;
}

namespace {

constexpr int kTerms = 5;
constexpr double kPowers[kTerms] = {-2, -1, 0, 1, 2};
const char* const kTermNames[kTerms] = {"quantization", "white", "bias_instability",
                                        "rate_random_walk", "rate_ramp"};

struct TermFit {
  const std::vector<AllanPoint>* curve;
  std::array<double, kTerms> scale;  // c_k = scale_k · v_k keeps every variable near 1
};

double model_avar(const TermFit& fit, const double* v, double tau) {
  double s = 0;
  for (int k = 0; k < kTerms; ++k) s += fit.scale[k] * v[k] * std::pow(tau, kPowers[k]);
  return s;
}

double term_objective(unsigned, const double* v, double* grad, void* data) {
  const auto& fit = *static_cast<const TermFit*>(data);
  double f = 0;
  if (grad) std::fill(grad, grad + kTerms, 0.0);
  for (const AllanPoint& p : *fit.curve) {
    const double model = std::max(model_avar(fit, v, p.tau_s), 1e-300);
    const double r = std::log(model) - std::log(p.adev * p.adev);
    const double w = 0.5 * p.edf;
    f += w * r * r;
    if (grad)
      for (int k = 0; k < kTerms; ++k)
        grad[k] += 2 * w * r * fit.scale[k] * std::pow(p.tau_s, kPowers[k]) / model;
  }
  return f;
}

}  // namespace

Result<NoiseTerms> fit_noise_terms(const std::vector<AllanPoint>& input) {
  std::vector<AllanPoint> curve;
  for (const AllanPoint& p : input)
    if (p.adev > 0 && std::isfinite(p.adev)) curve.push_back(p);
  if (curve.size() < 3)
    return bad_input("fewer than three points on the Allan curve: a longer record is needed");

  TermFit fit{&curve, {}};
  // Each term alone at v = 1 touches the curve from below at one point: the most it can be.
  for (int k = 0; k < kTerms; ++k) {
    double s = std::numeric_limits<double>::infinity();
    for (const AllanPoint& p : curve)
      s = std::min(s, p.adev * p.adev / std::pow(p.tau_s, kPowers[k]));
    fit.scale[k] = s;
  }
  nlopt::opt opt(nlopt::LD_MMA, kTerms);
  opt.set_lower_bounds(0.0);
  opt.set_upper_bounds(1.5);
  opt.set_min_objective(term_objective, &fit);
  opt.set_xtol_rel(1e-10);
  opt.set_ftol_rel(1e-14);
  opt.set_maxeval(20000);
  std::vector<double> v(kTerms, 0.2);
  double f = 0;
  NoiseTerms out;
  try {
    opt.optimize(v, f);
    out.message = "NLopt converged";
  } catch (const nlopt::roundoff_limited&) {
    out.message = "NLopt converged to round-off";
  } catch (const std::exception& e) {
    return bad_input(std::string("noise-term fit failed: ") + e.what());
  }

  // Gauss–Newton covariance of the active terms, inflated by the misfit when it is large.
  Eigen::MatrixXd j(static_cast<Eigen::Index>(curve.size()), kTerms);
  Eigen::VectorXd w(static_cast<Eigen::Index>(curve.size()));
  for (size_t i = 0; i < curve.size(); ++i) {
    const double model = std::max(model_avar(fit, v.data(), curve[i].tau_s), 1e-300);
    for (int k = 0; k < kTerms; ++k)
      j(static_cast<Eigen::Index>(i), k) = std::pow(curve[i].tau_s, kPowers[k]) / model;
    w[static_cast<Eigen::Index>(i)] = 0.5 * curve[i].edf;
  }
  std::vector<int> active;
  for (int k = 0; k < kTerms; ++k)
    if (fit.scale[k] * v[k] > 1e-12 * fit.scale[k]) active.push_back(k);
  std::array<double, kTerms> c{}, c_std{};
  for (int k = 0; k < kTerms; ++k) c[k] = fit.scale[k] * v[k];
  if (!active.empty()) {
    Eigen::MatrixXd ja(j.rows(), static_cast<Eigen::Index>(active.size()));
    for (size_t a = 0; a < active.size(); ++a)
      ja.col(static_cast<Eigen::Index>(a)) = j.col(active[a]);
    const Eigen::MatrixXd info = ja.transpose() * w.asDiagonal() * ja;
    const Eigen::MatrixXd cov = info.completeOrthogonalDecomposition().pseudoInverse();
    const double dof = static_cast<double>(curve.size()) - static_cast<double>(active.size());
    const double scale = dof > 0 ? std::max(1.0, f / dof) : 1.0;
    for (size_t a = 0; a < active.size(); ++a)
      c_std[active[a]] = std::sqrt(
          std::max(0.0, cov(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(a)) * scale));
  }
  // Amplitudes from coefficients: A = sqrt(c / f), σ_A = σ_c / (2·sqrt(c·f)).
  const double factors[kTerms] = {3.0, 1.0, 2 * std::numbers::ln2 / std::numbers::pi, 1.0 / 3.0,
                                  0.5};
  double amp[kTerms], amp_std[kTerms];
  for (int k = 0; k < kTerms; ++k) {
    amp[k] = std::sqrt(c[k] / factors[k]);
    amp_std[k] =
        c[k] > 0 ? c_std[k] / (2 * std::sqrt(c[k] * factors[k])) : std::sqrt(c_std[k] / factors[k]);
  }
  out.quantization = amp[0];
  out.quantization_std = amp_std[0];
  out.white = amp[1];
  out.white_std = amp_std[1];
  out.bias_instability = amp[2];
  out.bias_instability_std = amp_std[2];
  out.rate_random_walk = amp[3];
  out.rate_random_walk_std = amp_std[3];
  out.rate_ramp = amp[4];
  out.rate_ramp_std = amp_std[4];

  // The curve's own slopes, named by the term whose slope is nearest.
  for (size_t i = 0; i + 1 < curve.size(); ++i) {
    const double slope =
        std::log(curve[i + 1].adev / curve[i].adev) / std::log(curve[i + 1].tau_s / curve[i].tau_s);
    int nearest = 0;
    for (int k = 1; k < kTerms; ++k)
      if (std::abs(slope - kPowers[k] / 2) < std::abs(slope - kPowers[nearest] / 2)) nearest = k;
    out.slopes.push_back(
        {std::sqrt(curve[i].tau_s * curve[i + 1].tau_s), slope, kTermNames[nearest]});
  }
  return out;
}

AxisNoise analyse_axis_noise(std::span<const double> sums, double rate_hz,
                             const std::vector<int64_t>& sizes) {
  AxisNoise out;
  out.curve = overlapping_allan_deviation_of_sums(sums, rate_hz, sizes);
  auto terms = fit_noise_terms(out.curve);
  if (terms)
    out.terms = *terms;
  else
    out.terms_note = terms.error().message;
  return out;
}

}  // namespace gyrocal
