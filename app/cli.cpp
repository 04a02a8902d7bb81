#include "app/cli.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>

#include "app/procedure.hpp"
#include "app/text_report.hpp"
#include "io/atomic_file.hpp"
#include "io/c_header.hpp"
#include "io/fit_json.hpp"
#include "io/plan_file.hpp"

namespace gyrocal {

namespace {

int exit_code_for(const Error& e) {
  switch (e.code) {
    case ErrorCode::kBadInput:
    case ErrorCode::kUnidentified:
      return kExitBadInput;
    case ErrorCode::kIo:
    case ErrorCode::kDevice:
      return kExitFailure;
  }
  return kExitFailure;
}

int fail(const Error& e) {
  std::fflush(stdout);
  std::cerr << "gyrocal: error: " << e.message << "\n";
  return exit_code_for(e);
}

struct FitChoice {
  std::string method = "linear";
  std::string loss = "l2";
  FitMethod fit_method() const {
    return method == "nlopt" ? FitMethod::kNlopt : FitMethod::kLinear;
  }
  FitLoss fit_loss() const { return loss == "huber" ? FitLoss::kHuber : FitLoss::kL2; }
};

void add_fit_options(CLI::App* cmd, FitChoice& choice) {
  cmd->add_option("--method", choice.method,
                  "linear: closed form; nlopt: nonlinear refinement of the seed's parameters")
      ->check(CLI::IsMember({"linear", "nlopt"}))
      ->capture_default_str();
  cmd->add_option("--loss", choice.loss, "l2, or huber (robust; needs --method nlopt)")
      ->check(CLI::IsMember({"l2", "huber"}))
      ->capture_default_str();
}

int report_fit(const FitReport& report, const SessionData& session, bool trustworthy, bool json) {
  if (json)
    std::cout << session.fit.dump(2) << "\n";
  else
    std::cout << format_fit_report(report, session, trustworthy);
  std::cout.flush();
  return trustworthy ? kExitOk : kExitUntrustworthy;
}

struct RunArgs {
  ProcedureOptions procedure;
  std::vector<std::string> redo;
  std::optional<double> rpm;
  bool json = false;
  FitChoice fit;
};

int command_run(const RunArgs& args) {
  ProcedureOptions options = args.procedure;
  options.operator_rpm = args.rpm;
  auto opened = Procedure::open(options);
  if (!opened) return fail(opened.error());
  Procedure& procedure = *opened;
  const bool tty = ::isatty(STDERR_FILENO);
  for (const auto& id : args.redo) {
    Status s = procedure.redo(id);
    if (!s) return fail(s.error());
  }
  if (procedure.resumed() && tty)
    std::cerr << fmt::format("resuming session {}: {} of {} steps done\n", options.session_dir,
                             procedure.steps_done(), procedure.plan().steps.size());
  while (const auto index = procedure.next_step()) {
    const Step& step = procedure.plan().steps[*index];
    auto progress = [&](const StepProgress& p) {
      if (tty)
        std::cerr << fmt::format("\r[{}/{}] {:<10} {:6.1f} / {:.1f} s  {} samples", p.index + 1,
                                 p.count, step.id, p.elapsed_s, step.duration_s, p.samples)
                  << std::flush;
    };
    auto record = procedure.capture(*index, progress);
    if (tty) std::cerr << "\r\033[K";
    if (!record) return fail(record.error());
    if (tty)
      std::cerr << fmt::format("[{}/{}] ", *index + 1, procedure.plan().steps.size())
                << format_step_line(*record, step) << "\n";
  }
  auto report = procedure.fit(args.fit.fit_method(), args.fit.fit_loss());
  if (!report) return fail(report.error());
  return report_fit(*report, procedure.session().data(), procedure.trustworthy(*report), args.json);
}

int command_fit(const std::string& dir, const FitChoice& choice, bool json) {
  auto session = SessionStore::open(dir);
  if (!session) return fail(session.error());
  auto report = fit_session(*session, choice.fit_method(), choice.fit_loss());
  if (!report) return fail(report.error());
  return report_fit(*report, session->data(),
                    report->trustworthy(session->data().plan.fit.p_value_min), json);
}

int command_export(const std::string& dir, const std::string& format, const std::string& output) {
  auto session = SessionStore::open(dir);
  if (!session) return fail(session.error());
  auto fit = fit_from_json(session->data().fit);
  if (!fit) return fail(fit.error());
  std::string text;
  if (format == "json") {
    text = fit->json.dump(2) + "\n";
  } else {
    const SessionData& d = session->data();
    text = render_c_header(
        *fit, {utc_now_iso8601(), GYROCAL_VERSION, d.source_spec,
               d.plan.name + " (" + std::to_string(d.plan.steps.size()) + " steps)", dir});
  }
  if (output.empty() || output == "-") {
    std::cout << text;
    return kExitOk;
  }
  Status written = write_file_atomic(output, text);
  if (!written) return fail(written.error());
  std::cerr << "wrote " << output << "\n";
  return kExitOk;
}

int command_plan_show(const std::string& plan_arg) {
  auto plan = load_plan(plan_arg);
  if (!plan) return fail(plan.error());
  std::cout << plan_to_toml(*plan);
  return kExitOk;
}

}  // namespace

int run_cli(int argc, char** argv) {
  CLI::App app{"gyrocal: calibrate a 3-axis gyroscope on a turntable"};
  app.set_version_flag("--version", std::string("gyrocal ") + GYROCAL_VERSION);
  app.require_subcommand(1);

  RunArgs run;
  auto* run_cmd =
      app.add_subcommand("run", "capture every step of the plan (resuming a session), then fit");
  run_cmd->add_option("--source", run.procedure.source,
                      "source spec: sim[,key=value...] or replay:DIR (new session: sim)");
  run_cmd->add_option("--plan", run.procedure.plan,
                      "plan file, or 'default' (new session: default)");
  run_cmd
      ->add_option("--session", run.procedure.session_dir, "session directory, created or resumed")
      ->capture_default_str();
  run_cmd->add_option("--rpm", run.rpm,
                      "turntable speed measured by the operator (tachometer), rpm");
  run_cmd->add_option("--redo", run.redo, "capture this step again (repeatable)");
  run_cmd->add_flag("--json", run.json, "print the fit as JSON (docs/json.md)");
  add_fit_options(run_cmd, run.fit);

  std::string fit_session_dir;
  FitChoice fit_choice;
  bool fit_json = false;
  auto* fit_cmd = app.add_subcommand("fit", "fit a session's captured steps again");
  fit_cmd->add_option("--session", fit_session_dir, "session directory")->required();
  fit_cmd->add_flag("--json", fit_json, "print the fit as JSON");
  add_fit_options(fit_cmd, fit_choice);

  std::string export_session, export_format = "json", export_output;
  auto* export_cmd =
      app.add_subcommand("export", "write a session's fit as parameters JSON or a C header");
  export_cmd->add_option("--session", export_session, "session directory")->required();
  export_cmd->add_option("--format", export_format, "json or header")
      ->check(CLI::IsMember({"json", "header"}))
      ->capture_default_str();
  export_cmd->add_option("-o,--output", export_output, "output file (default: standard output)");

  std::string plan_arg = "default";
  auto* plan_cmd = app.add_subcommand("plan", "plans");
  plan_cmd->require_subcommand(1);
  auto* plan_show = plan_cmd->add_subcommand("show", "print a plan as a TOML file to edit");
  plan_show->add_option("--plan", plan_arg, "plan file, or 'default'")->capture_default_str();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kExitOk : kExitBadInput;
  }
  if (run_cmd->parsed()) return command_run(run);
  if (fit_cmd->parsed()) return command_fit(fit_session_dir, fit_choice, fit_json);
  if (export_cmd->parsed()) return command_export(export_session, export_format, export_output);
  if (plan_show->parsed()) return command_plan_show(plan_arg);
  return kExitBadInput;
}

}  // namespace gyrocal
