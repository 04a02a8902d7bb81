// `gyrocal report`: one self-contained HTML file (the plots inline as SVG) that a calibration
// engineer can file and show: the device and source, the plan, the parameters with standard
// errors and 95 % intervals, the verdict and its reasons, the plan's predicted against the
// achieved uncertainty, every step's checks, and plots (docs/report.md).
#pragma once

#include <string>
#include <vector>

#include "core/base/result.hpp"
#include "io/session/session_store.hpp"

namespace gyrocal {

struct ReportDocument {
  std::string html;
  // What could not be drawn and why (also listed at the document's end).
  std::vector<std::string> problems;
};

// The document for a fitted session. Every number in it is the session's stored fit's.
Result<ReportDocument> report_html(const SessionStore& session);

}  // namespace gyrocal
