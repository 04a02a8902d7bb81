#include "app/commands/fit_commands.hpp"

#include <fmt/format.h>

#include <iostream>
#include <memory>
#include <string>

#include "app/commands/fit_output.hpp"
#include "app/exit/exit_code.hpp"
#include "app/procedure/export.hpp"
#include "app/procedure/procedure.hpp"
#include "io/files/atomic_file.hpp"
#include "io/session/fit_record.hpp"

namespace gyrocal {

namespace {

struct FitArgs {
  std::string session_dir;
  FitChoice fit;
  bool json = false;
};

int command_fit(const FitArgs& args) {
  auto session = SessionStore::open(args.session_dir);
  if (!session) return fail_fit(session.error(), nullptr, args.json);
  auto report = fit_session(*session, args.fit.fit_method(), args.fit.fit_loss());
  if (!report) return fail_fit(report.error(), &session->data(), args.json);
  return print_fit(*report, session->data(), args.json);
}

struct ExportArgs {
  std::string session_dir;
  std::string format = "json";
  std::string output;
  bool force = false;
};

int command_export(const ExportArgs& args) {
  auto session = SessionStore::open(args.session_dir);
  if (!session) return fail(session.error());
  auto fit = stored_fit(*session);
  if (!fit) return fail(fit.error());
  // A production fixture must not flash what the verdict refused: nothing is written unless
  // asked for by name, and then the file says so (GYROCAL_TRUSTWORTHY 0, the verdict).
  if (!fit->verdict.accepted) {
    std::string why;
    for (const std::string& r : fit->verdict.reasons) why += "\n  - " + r;
    const std::string what = fmt::format("the fit of session {} is {}:{}", args.session_dir,
                                         to_string(fit->verdict.status), why);
    if (!args.force) {
      std::cerr << "gyrocal: error: " << what
                << "\nnothing written: fix the plan (gyrocal plan check --session "
                << args.session_dir << "), or export it anyway with --force\n";
      return kExitUntrustworthy;
    }
    std::cerr << "gyrocal: warning: " << what << "\nexported anyway (--force); the file says so\n";
  }
  auto text = export_text(*session, args.format);
  if (!text) return fail(text.error());
  if (args.output.empty() || args.output == "-") {
    std::cout << *text;
    return kExitOk;
  }
  Status written = write_file_atomic(args.output, *text);
  if (!written) return fail(written.error());
  std::cerr << "wrote " << args.output << "\n";
  return kExitOk;
}

}  // namespace

void add_fit_command(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<FitArgs>();
  auto* cmd = app.add_subcommand("fit", "fit a session's captured steps again");
  cmd->add_option("--session", args->session_dir, "session directory")->required();
  cmd->add_flag("--json", args->json, "print the fit as JSON");
  add_fit_options(cmd, args->fit);
  cmd->callback([args, &exit_code] { exit_code = command_fit(*args); });
}

void add_export_command(CLI::App& app, int& exit_code) {
  auto args = std::make_shared<ExportArgs>();
  auto* cmd =
      app.add_subcommand("export", "write a session's fit as parameters JSON or a C header");
  cmd->add_option("--session", args->session_dir, "session directory")->required();
  cmd->add_option("--format", args->format, "json or header")
      ->check(CLI::IsMember({"json", "header"}))
      ->capture_default_str();
  cmd->add_option("-o,--output", args->output, "output file (default: standard output)");
  cmd->add_flag("--force", args->force,
                "export a fit that is not trustworthy (exit 3 otherwise); the file says so");
  cmd->callback([args, &exit_code] { exit_code = command_export(*args); });
}

}  // namespace gyrocal
