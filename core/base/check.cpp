#include "core/base/check.hpp"

namespace gyrocal {

const char* to_string(CheckStatus status) {
  switch (status) {
    case CheckStatus::kPass:
      return "pass";
    case CheckStatus::kWarn:
      return "warn";
    case CheckStatus::kFail:
      return "fail";
    case CheckStatus::kNotApplicable:
      return "n/a";
  }
  return "n/a";
}

static int rank(CheckStatus s) {
  switch (s) {
    case CheckStatus::kNotApplicable:
      return 0;
    case CheckStatus::kPass:
      return 1;
    case CheckStatus::kWarn:
      return 2;
    case CheckStatus::kFail:
      return 3;
  }
  return 0;
}

CheckStatus worst(CheckStatus a, CheckStatus b) {
  return rank(a) >= rank(b) ? a : b;
}

}  // namespace gyrocal
