// The sanitizer build checks memory, not statistics, at a tenth of the Release build's speed or
// less (a whole run's fit there takes half a minute): its Monte Carlo tests draw a smoke set, a
// few runs through every path, and judge it by the same rules at the sampling error its size
// gives, so that it can still fail. The Release build draws them in full.
#pragma once

#include <cmath>

#ifndef GYROCAL_SANITIZED
#define GYROCAL_SANITIZED 0
#endif

namespace gyrocal::testing {

inline constexpr bool kSanitized = GYROCAL_SANITIZED;

// `full` runs in the Release build, `smoke` under the sanitizers.
constexpr int runs_for_build(int full, int smoke) {
  return kSanitized ? smoke : full;
}

// A tolerance set for `full` runs, at `runs`: a sampling error shrinks as 1/√runs.
inline double tolerance_at(double tolerance, int full, int runs) {
  return tolerance * std::sqrt(static_cast<double>(full) / static_cast<double>(runs));
}

}  // namespace gyrocal::testing
