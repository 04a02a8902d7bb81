// A session's calibration in the device's history (docs/history.md): each sensor's parameters
// with their standard errors, recorded at every export and every run that ends trustworthy.
// Nothing in the workflow needs the history: where it cannot be written (no home, a read-only
// one, a file that is not a history) the calibration goes on and a note says why.
#pragma once

#include <string>

#include "core/fit/fit.hpp"
#include "io/history/history_db.hpp"
#include "io/session/session_store.hpp"

namespace gyrocal {

// --history PATH, --no-history, --device NAME.
struct HistoryOptions {
  std::string path;    // empty: default_history_path()
  bool off = false;    // --no-history
  std::string device;  // empty: the source's identity (Source::identity)
};

// The calibration of `session` as the history keeps it: `kind` "run" or "export", `format`
// the export's. The device and time are set by record_history.
HistoryEntry history_entry(const SessionStore& session, const FitReport& fit,
                           const std::string& kind, const std::string& format);

// Records the entry for the device `options` or the session names; the line to print: what
// was recorded, or why nothing was (empty with --no-history).
std::string record_history(const HistoryOptions& options, HistoryEntry entry,
                           const SessionStore& session);

// The device a session's calibrations are kept under: --device, else its source's identity;
// empty when neither names one.
std::string history_device(const HistoryOptions& options, const SessionStore& session);

}  // namespace gyrocal
