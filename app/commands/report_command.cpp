#include "app/commands/report_command.hpp"

#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

#include "app/commands/history_command.hpp"
#include "app/exit/exit_code.hpp"
#include "app/report/report.hpp"
#include "io/files/atomic_file.hpp"

namespace gyrocal {

namespace {

struct ReportArgs {
  std::string session_dir;
  std::string output = "report.html";
  HistoryOptions history;
};

// The session's device's calibrations, where there is a history to read: missing, or off,
// the report has no history section; unreadable, the section says why.
ReportHistory read_history(const HistoryOptions& options, const SessionStore& session) {
  ReportHistory out;
  if (options.off) return out;
  out.device = history_device(options, session);
  if (out.device.empty()) return out;
  std::string why;
  const std::string path = history_path(options.path, &why);
  if (path.empty()) {
    out.note = "no calibration history: " + why;
    return out;
  }
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    out.note = "no calibration history at " + path + " yet";
    return out;
  }
  auto db = HistoryDb::open(path, false);
  if (!db) {
    out.note = db.error().message;
    return out;
  }
  auto entries = db->entries(out.device);
  if (!entries) {
    out.note = entries.error().message;
    return out;
  }
  out.entries = std::move(*entries);
  return out;
}

// Exit 1 when a part of the report could not be drawn: the file is written, and says what.
int command_report(const ReportArgs& args) {
  auto session = SessionStore::open(args.session_dir);
  if (!session) return fail(session.error());
  auto report = report_html(*session, read_history(args.history, *session));
  if (!report) return fail(report.error());
  Status written = write_file_atomic(args.output, report->html);
  if (!written) return fail(written.error());
  for (const std::string& problem : report->problems)
    std::cerr << "gyrocal: report: " << problem << "\n";
  std::cerr << "wrote " << args.output << "\n";
  return report->problems.empty() ? kExitOk : kExitFailure;
}

}  // namespace

void add_report_command(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<ReportArgs>();
  auto* cmd = app.add_subcommand("report",
                                 "a calibration report with plots, one HTML file (docs/report.md)");
  cmd->add_option("--session", args->session_dir, "session directory (fitted)")->required();
  cmd->add_option("-o,--output", args->output, "the HTML file to write")->capture_default_str();
  add_history_options(cmd, args->history);
  cmd->callback([args, &exit_code] { exit_code = command_report(*args); });
}

}  // namespace gyrocal
