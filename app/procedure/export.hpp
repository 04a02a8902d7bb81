// The session's calibration as a file: the fit's JSON, or the C header for firmware (with the
// noise figures of the session's static steps). `gyrocal export`, and the wizard's export key:
// which files it writes, and when it asks first.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "app/procedure/noise_analysis.hpp"
#include "core/base/result.hpp"
#include "core/fit/fit.hpp"
#include "io/session/session_store.hpp"

namespace gyrocal {

// `format`: "json" or "header". An error when the session has no fit. The header carries the
// noise figures of `noise` (analyse_static_steps); without it, of the session's static steps.
Result<std::string> export_text(const SessionStore& session, const std::string& format,
                                const std::vector<StaticStepNoise>& noise);
Result<std::string> export_text(const SessionStore& session, const std::string& format);

// The wizard's export: gyro_cal.json, gyro_cal.h and, with a static step, Kalibr's imu.yaml,
// each written atomically into the session directory, from the static steps' noise as the
// results analysed it (`noise`: when that analysis failed, nothing is written). The files
// written in order, and the failure that stopped the rest, if one did.
struct ExportedFiles {
  std::vector<std::string> paths;
  std::optional<Error> failure;
};
ExportedFiles export_session_files(const SessionStore& session,
                                   const Result<std::vector<StaticStepNoise>>& noise);

// The question to ask before exporting a fit that is not trustworthy (it is then exported
// marked GYROCAL_TRUSTWORTHY 0); none for a trustworthy one.
std::optional<std::string> export_question(const FitReport& report);

}  // namespace gyrocal
