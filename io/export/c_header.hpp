// The firmware export: a C header (C99 and C++) holding the correction matrix and bias as
// `static const float` and an inline function that applies them, w = C·(w_meas − b), with
// comments giving units, date, source, plan, residual σ and standard errors (docs/header.md);
// beside it the accelerometer's (gyrocal_accel_apply) and the magnetometer's (gyrocal_mag_apply)
// where the session calibrated them.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/fit/fit.hpp"
#include "core/fit/sensor_fits.hpp"

namespace gyrocal {

struct HeaderInfo {
  std::string generated_at;
  std::string gyrocal_version;
  std::string source;
  std::string plan;
  std::string session;
  std::vector<std::string> noise;  // lines for the comment: the noise figures, when measured
  // The accelerometer's and the magnetometer's calibrations from the same session: their
  // apply functions when fitted, else a comment saying why not.
  std::optional<AccelResult> accel;
  std::optional<MagResult> mag;
};

std::string render_c_header(const FitReport& fit, const HeaderInfo& info);

// Printable ASCII only, no comment terminators, bounded length: safe inside a C comment.
std::string sanitize_for_comment(const std::string& text);

}  // namespace gyrocal
