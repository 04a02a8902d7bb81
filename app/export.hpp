// The session's calibration as a file: the fit's JSON, or the C header for firmware (with the
// noise figures of the session's static steps). `gyrocal export` and the wizard's export key.
#pragma once

#include <string>

#include "core/result.hpp"
#include "io/session/session_store.hpp"

namespace gyrocal {

// `format`: "json" or "header". An error when the session has no fit.
Result<std::string> export_text(const SessionStore& session, const std::string& format);

}  // namespace gyrocal
