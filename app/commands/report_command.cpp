#include "app/commands/report_command.hpp"

#include <iostream>
#include <memory>
#include <string>

#include "app/exit/exit_code.hpp"
#include "app/report/report.hpp"
#include "io/files/atomic_file.hpp"

namespace gyrocal {

namespace {

struct ReportArgs {
  std::string session_dir;
  std::string output = "report.html";
};

// Exit 1 when a part of the report could not be drawn: the file is written, and says what.
int command_report(const ReportArgs& args) {
  auto session = SessionStore::open(args.session_dir);
  if (!session) return fail(session.error());
  auto report = report_html(*session);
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
  cmd->callback([args, &exit_code] { exit_code = command_report(*args); });
}

}  // namespace gyrocal
