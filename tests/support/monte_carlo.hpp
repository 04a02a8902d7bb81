// What the Monte Carlo tests judge their samples by: p-values against the uniform distribution.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

namespace gyrocal::testing {

// Kolmogorov–Smirnov distance of a sample from the uniform distribution on [0, 1].
inline double ks_uniform_distance(std::vector<double> p) {
  std::sort(p.begin(), p.end());
  const auto n = static_cast<double>(p.size());
  double d = 0;
  for (size_t i = 0; i < p.size(); ++i)
    d = std::max({d, (static_cast<double>(i) + 1) / n - p[i], p[i] - static_cast<double>(i) / n});
  return d;
}

// The KS test's critical distance at the 1 % level, for n large (Smirnov's asymptotic form).
inline double ks_critical_1pct(size_t n) {
  return 1.628 / std::sqrt(static_cast<double>(n));
}

}  // namespace gyrocal::testing
