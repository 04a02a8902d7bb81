// The firmware export: a C header (C99 and C++) holding the correction matrix and bias as
// `static const float` and an inline function that applies them, w = C·(w_meas − b), with
// comments giving units, date, source, plan, residual σ and standard errors (docs/header.md).
#pragma once

#include <string>
#include <vector>

#include "core/fit/fit.hpp"

namespace gyrocal {

struct HeaderInfo {
  std::string generated_at;
  std::string gyrocal_version;
  std::string source;
  std::string plan;
  std::string session;
  std::vector<std::string> noise;  // lines for the comment: the noise figures, when measured
};

std::string render_c_header(const FitReport& fit, const HeaderInfo& info);

// Printable ASCII only, no comment terminators, bounded length: safe inside a C comment.
std::string sanitize_for_comment(const std::string& text);

}  // namespace gyrocal
