#include "core/base/distributions.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace gyrocal {

// Series for P(a, x), good for x < a + 1 (Numerical Recipes §6.2).
static double lower_series(double a, double x) {
  double sum = 1.0 / a, term = sum, ap = a;
  for (int i = 0; i < 10000; ++i) {
    ap += 1;
    term *= x / ap;
    sum += term;
    if (std::abs(term) < std::abs(sum) * 1e-16) break;
  }
  return sum * std::exp(-x + a * std::log(x) - std::lgamma(a));
}

// Continued fraction for Q(a, x), good for x ≥ a + 1 (modified Lentz).
static double upper_fraction(double a, double x) {
  constexpr double kTiny =
      std::numeric_limits<double>::min() / std::numeric_limits<double>::epsilon();
  double b = x + 1 - a, c = 1 / kTiny, d = 1 / b, h = d;
  for (int i = 1; i < 10000; ++i) {
    const double an = -i * (i - a);
    b += 2;
    d = an * d + b;
    if (std::abs(d) < kTiny) d = kTiny;
    c = b + an / c;
    if (std::abs(c) < kTiny) c = kTiny;
    d = 1 / d;
    const double delta = d * c;
    h *= delta;
    if (std::abs(delta - 1) < 1e-16) break;
  }
  return std::exp(-x + a * std::log(x) - std::lgamma(a)) * h;
}

double regularized_gamma_q(double a, double x) {
  if (x <= 0) return 1.0;
  if (x < a + 1) return 1.0 - lower_series(a, x);
  return upper_fraction(a, x);
}

double chi_square_p_value(double chi2, int dof) {
  return chi_square_p_value(chi2, static_cast<double>(dof));
}

double chi_square_p_value(double chi2, double dof) {
  if (!(dof > 0)) return std::numeric_limits<double>::quiet_NaN();
  return regularized_gamma_q(0.5 * dof, 0.5 * chi2);
}

// Continued fraction for I_x(a, b), good for x < (a + 1) / (a + b + 2) (modified Lentz,
// Numerical Recipes §6.4).
static double beta_fraction(double a, double b, double x) {
  constexpr double kTiny =
      std::numeric_limits<double>::min() / std::numeric_limits<double>::epsilon();
  const double qab = a + b, qap = a + 1, qam = a - 1;
  double c = 1, d = 1 - qab * x / qap;
  if (std::abs(d) < kTiny) d = kTiny;
  d = 1 / d;
  double h = d;
  for (int m = 1; m < 10000; ++m) {
    const double m2 = 2.0 * m;
    double aa = m * (b - m) * x / ((qam + m2) * (a + m2));
    d = 1 + aa * d;
    if (std::abs(d) < kTiny) d = kTiny;
    c = 1 + aa / c;
    if (std::abs(c) < kTiny) c = kTiny;
    d = 1 / d;
    h *= d * c;
    aa = -(a + m) * (qab + m) * x / ((a + m2) * (qap + m2));
    d = 1 + aa * d;
    if (std::abs(d) < kTiny) d = kTiny;
    c = 1 + aa / c;
    if (std::abs(c) < kTiny) c = kTiny;
    d = 1 / d;
    const double delta = d * c;
    h *= delta;
    if (std::abs(delta - 1) < 1e-16) break;
  }
  return h;
}

double regularized_beta(double a, double b, double x) {
  if (x <= 0) return 0.0;
  if (x >= 1) return 1.0;
  const double front = std::exp(std::lgamma(a + b) - std::lgamma(a) - std::lgamma(b) +
                                a * std::log(x) + b * std::log1p(-x));
  if (x < (a + 1) / (a + b + 2)) return front * beta_fraction(a, b, x) / a;
  return 1.0 - front * beta_fraction(b, a, 1 - x) / b;
}

double student_t_cdf(double t, double dof) {
  const double tail = 0.5 * regularized_beta(0.5 * dof, 0.5, dof / (dof + t * t));
  return t >= 0 ? 1.0 - tail : tail;
}

double digamma(double x) {
  double result = 0;
  for (; x < 12; x += 1) result -= 1 / x;  // ψ(x) = ψ(x + 1) − 1/x
  const double f = 1 / (x * x);
  return result + std::log(x) - 0.5 / x -
         f * (1.0 / 12 - f * (1.0 / 120 - f * (1.0 / 252 - f * (1.0 / 240))));
}

double trigamma(double x) {
  double result = 0;
  for (; x < 12; x += 1) result += 1 / (x * x);  // ψ'(x) = ψ'(x + 1) + 1/x²
  const double f = 1 / (x * x);
  return result + 1 / x + f / 2 +
         f / x * (1.0 / 6 - f * (1.0 / 30 - f * (1.0 / 42 - f * (1.0 / 30))));
}

namespace {
// The standard normal quantile to 4.5e-4 (Abramowitz & Stegun 26.2.23): a starting point only.
double rough_normal_quantile(double p) {
  const double q = p < 0.5 ? p : 1 - p;
  const double t = std::sqrt(-2 * std::log(q));
  const double z = t - (2.515517 + t * (0.802853 + t * 0.010328)) /
                           (1 + t * (1.432788 + t * (0.189269 + t * 0.001308)));
  return p < 0.5 ? -z : z;
}
}  // namespace

// Newton's method on the CDF from the Wilson–Hilferty approximation, kept inside a bracket
// that every evaluation narrows (a step that leaves it bisects instead): a handful of
// evaluations where bisection alone takes fifty, which matters at the millions of degrees of
// freedom of a long record's Allan points, where each evaluation sums thousands of terms.
double chi_square_quantile(double p, double dof) {
  if (!(p > 0 && p < 1) || !(dof > 0)) return std::numeric_limits<double>::quiet_NaN();
  const double a = 0.5 * dof, log_norm = std::lgamma(a) + a * std::log(2.0);
  const double v = 2 / (9 * dof);
  double x = dof * std::pow(std::max(0.0, 1 - v + rough_normal_quantile(p) * std::sqrt(v)), 3);
  double lo = 0, hi = std::numeric_limits<double>::infinity();
  if (!(x > 0)) x = dof * 1e-3;
  for (int i = 0; i < 400; ++i) {
    const double cdf = 1 - regularized_gamma_q(a, 0.5 * x);
    (cdf < p ? lo : hi) = x;
    const double density = std::exp((a - 1) * std::log(x) - 0.5 * x - log_norm);
    double next = density > 0 ? x - (cdf - p) / density : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = std::isfinite(hi) ? 0.5 * (lo + hi) : 2 * x;
    if (std::abs(next - x) <= 1e-14 * x) return next;
    x = next;
  }
  return x;
}

double student_t_quantile(double p, double dof) {
  if (!(p > 0 && p < 1) || !(dof > 0)) return std::numeric_limits<double>::quiet_NaN();
  if (p < 0.5) return -student_t_quantile(1 - p, dof);
  // Bracket, then bisect: the CDF is monotone, and 200 halvings reach round-off.
  double lo = 0, hi = 1;
  while (student_t_cdf(hi, dof) < p && hi < 1e300) hi *= 2;
  for (int i = 0; i < 200 && hi - lo > 1e-15 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (student_t_cdf(mid, dof) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double p_value_from_draws(const std::vector<double>& draws, double observed) {
  const auto n = static_cast<double>(draws.size());
  const auto exceed = static_cast<double>(
      std::count_if(draws.begin(), draws.end(), [&](double c) { return c >= observed; }));
  constexpr double kDenseTail = 20;
  if (exceed >= kDenseTail) return (exceed + 1) / (n + 1);
  double mean = 0;
  for (double c : draws) mean += c / n;
  double m2 = 0, m3 = 0;
  for (double c : draws) {
    m2 += (c - mean) * (c - mean) / n;
    m3 += (c - mean) * (c - mean) * (c - mean) / n;
  }
  if (!(n > 2 && m2 > 0)) return (exceed + 1) / (n + 1);
  const double skew = m3 / std::pow(m2, 1.5);
  if (!(skew > 0.05)) return 0.5 * std::erfc((observed - mean) / std::sqrt(2 * m2));
  const double nu = 8 / (skew * skew), c = std::sqrt(m2 / (2 * nu)), shift = mean - c * nu;
  return chi_square_p_value(std::max(0.0, (observed - shift) / c), nu);
}

}  // namespace gyrocal
