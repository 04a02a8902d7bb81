// What a live check reports: a status, the figure it judged, the threshold it was judged by,
// and one line for the operator that says what it saw and what to do.
#pragma once

#include <string>

namespace gyrocal {

enum class CheckStatus { kPass, kWarn, kFail, kNotApplicable };
const char* to_string(CheckStatus status);

struct CheckResult {
  CheckStatus status = CheckStatus::kNotApplicable;
  double value = 0;
  double threshold = 0;
  std::string reason;
};

// Worst of two: fail > warn > pass > not applicable.
CheckStatus worst(CheckStatus a, CheckStatus b);

}  // namespace gyrocal
