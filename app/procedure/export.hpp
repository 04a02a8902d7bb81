// The session's calibration as a file: the fit's JSON, or the C header for firmware (with the
// noise figures of the session's static steps). `gyrocal export` and the wizard's export key.
#pragma once

#include <string>
#include <vector>

#include "app/procedure/noise_analysis.hpp"
#include "core/base/result.hpp"
#include "io/session/session_store.hpp"

namespace gyrocal {

// `format`: "json" or "header". An error when the session has no fit. The header carries the
// noise figures of `noise` (analyse_static_steps); without it, of the session's static steps.
Result<std::string> export_text(const SessionStore& session, const std::string& format,
                                const std::vector<StaticStepNoise>& noise);
Result<std::string> export_text(const SessionStore& session, const std::string& format);

}  // namespace gyrocal
