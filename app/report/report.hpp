// `gyrocal report`: one self-contained HTML file (the plots inline as SVG) that a calibration
// engineer can file and show: the device and source, the plan, the parameters with standard
// errors and 95 % intervals, the verdict and its reasons, the plan's predicted against the
// achieved uncertainty, every step's checks, and plots (docs/report.md).
#pragma once

#include <string>
#include <vector>

#include "core/base/result.hpp"
#include "io/history/history_db.hpp"
#include "io/session/session_store.hpp"

namespace gyrocal {

struct ReportDocument {
  std::string html;
  // What could not be drawn and why (also listed at the document's end).
  std::vector<std::string> problems;
};

// The device's calibration history, as the report shows it (docs/history.md): read by the
// caller, so the report itself opens no database.
struct ReportHistory {
  std::string device;                 // empty: no history section
  std::vector<HistoryEntry> entries;  // oldest first
  std::string note;                   // why there is none, when there is none
};

// The document for a fitted session. Every number in it is the session's stored fit's, or its
// device's history's.
Result<ReportDocument> report_html(const SessionStore& session, const ReportHistory& history = {});

}  // namespace gyrocal
