#include "core/chi_square.hpp"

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
  if (dof <= 0) return std::numeric_limits<double>::quiet_NaN();
  return regularized_gamma_q(0.5 * dof, 0.5 * chi2);
}

}  // namespace gyrocal
