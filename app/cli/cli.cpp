#include "app/cli/cli.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <sstream>
#include <string_view>

#include "app/commands/capture_commands.hpp"
#include "app/commands/device_commands.hpp"
#include "app/procedure/export.hpp"
#include "app/cli/interrupt.hpp"
#include "app/procedure/noise_analysis.hpp"
#include "app/procedure/placement_monitor.hpp"
#include "app/procedure/plan_advice.hpp"
#include "app/commands/plan_commands.hpp"
#include "app/procedure/procedure.hpp"
#include "app/report/report.hpp"
#include "app/report/report_plots.hpp"
#include "app/procedure/text_report.hpp"
#include "app/wizard/wizard.hpp"
#include "app/wizard/wizard_view.hpp"
#include "io/formats/fit_json.hpp"
#include "io/formats/json_text.hpp"
#include "io/formats/noise_export.hpp"
#include "io/formats/plan_file.hpp"
#include "io/report/gnuplot.hpp"
#include "io/session/atomic_file.hpp"
#include "io/sources/source.hpp"

namespace gyrocal {

int exit_code_for(const Error& e) {
  switch (e.code) {
    case ErrorCode::kBadInput:
    case ErrorCode::kUnidentified:
      return kExitBadInput;
    case ErrorCode::kIo:
    case ErrorCode::kDevice:
    case ErrorCode::kSolver:
      return kExitFailure;
    case ErrorCode::kInterrupted: {
      const int code = interrupted_exit_code();
      return code ? code : kExitFailure;
    }
  }
  return kExitFailure;
}

int fail(const Error& e, bool json) {
  if (json) std::cout << json_text(error_to_json(e));
  std::fflush(stdout);
  std::cout.flush();
  std::cerr << "gyrocal: error: " << e.message << "\n";
  return exit_code_for(e);
}

bool json_requested(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg == "--") return false;
    if (arg == "--json") return true;
  }
  return false;
}

namespace {

// With --json a script gets one document on standard output whatever happens: the failure
// as JSON (the session's steps when there is a session), the message on standard error.
int fail_json(const Error& e, const SessionData* session, int exit_code) {
  std::cout << json_text(failure_to_json(e, session)) << std::flush;
  std::cerr << "gyrocal: error: " << e.message << "\n";
  return exit_code;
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

int report_fit(const FitReport& report, const SessionData& session, bool json) {
  if (json)
    std::cout << json_text(session.fit);
  else
    std::cout << format_fit_report(report, session);
  std::cout.flush();
  return report.verdict.accepted ? kExitOk : kExitUntrustworthy;
}

struct RunArgs {
  ProcedureOptions procedure;
  std::vector<std::string> redo;
  std::optional<double> rpm;
  bool json = false;
  bool auto_start = false;  // a live device: start each step when the cube is placed
  FitChoice fit;
};

// Before a step on a live device: the operator places the cube, and the step starts when a
// line arrives on standard input or, with --auto, when the pose and the rate are right. What
// it waits for is said on standard error. Standard input at its end starts at once.
// `input_ended` is set, and kept by the caller, once standard input has ended.
Status wait_for_placement(Procedure& procedure, size_t index, bool auto_start, bool& input_ended) {
  const Step& step = procedure.plan().steps[index];
  std::cerr << fmt::format("[{}/{}] {}: {}; {}\n", index + 1, procedure.plan().steps.size(),
                           step.id, placement_instruction(step),
                           auto_start ? "the step starts when the pose and the rate are right"
                                      : "press Enter when it is placed");
  if (!auto_start) {
    std::string line;
    if (!input_ended && !std::getline(std::cin, line)) {
      input_ended = true;
      std::cerr << "gyrocal: note: standard input has ended: every step starts at once\n";
    }
    return ok_status();
  }
  PlacementMonitor monitor(procedure.source(), procedure.plan(), step);
  std::string said;
  auto said_at = std::chrono::steady_clock::now() - std::chrono::seconds(10);
  const bool tty = ::isatty(STDERR_FILENO);
  for (;;) {
    if (interrupting_signal())
      return Error{ErrorCode::kInterrupted,
                   fmt::format("interrupted ({}) while waiting for the placement of step {}",
                               strsignal(interrupting_signal()), step.id)};
    Status polled = monitor.poll(std::chrono::milliseconds(100));
    if (!polled) return polled;
    const PlacementView v = monitor.view();
    if (v.ready) break;
    // Said again when it changes, and every five seconds otherwise: never a silent wait.
    const auto now = std::chrono::steady_clock::now();
    if (v.waiting != said || now - said_at > std::chrono::seconds(5)) {
      std::cerr << (tty ? "\r" : "") << v.waiting << (tty ? "\033[K" : "\n") << std::flush;
      said = v.waiting;
      said_at = now;
    }
  }
  if (tty) std::cerr << "\r\033[K";
  return ok_status();
}

// The progress line of the step being captured (or, for a replay, read through before the
// session is written), redrawn in place on a terminal.
void print_progress(const StepProgress& p) {
  std::string status;
  if (!p.waiting.empty())
    status = " " + p.waiting;  // never a silent wait
  else if (p.checks)
    for (const auto& [name, r] :
         {std::pair{"rpm", &p.checks->rpm}, std::pair{"osc", &p.checks->oscillation},
          std::pair{"res", &p.checks->resolution}, std::pair{"pose", &p.checks->pose}})
      status += fmt::format(" {} {}", name, to_string(r->status));
  std::cerr << fmt::format("\r[{}/{}] {:<10} {:6.1f} / {:.1f} s  {} samples {}\033[K", p.index + 1,
                           p.count, p.step->id, p.elapsed_s, p.step->duration_s, p.samples, status)
            << std::flush;
}

int command_run(const RunArgs& args) {
  // Ctrl-C, SIGTERM and SIGHUP stop the step in progress within a poll, keeping the session.
  catch_interrupts();
  ProcedureOptions options = args.procedure;
  options.operator_rpm = args.rpm;
  const bool tty = ::isatty(STDERR_FILENO);
  const ProgressFn progress = tty ? ProgressFn(print_progress) : ProgressFn();
  auto opened = Procedure::open(options, progress);
  if (tty) std::cerr << "\r\033[K";
  if (!opened)
    return args.json ? fail_json(opened.error(), nullptr, exit_code_for(opened.error()))
                     : fail(opened.error());
  Procedure& procedure = *opened;
  for (const std::string& note : procedure.notes()) std::cerr << "gyrocal: note: " << note << "\n";
  auto failed_run = [&](const Error& e, int exit_code) {
    if (args.json) return fail_json(e, &procedure.session().data(), exit_code);
    fail(e);
    return exit_code;
  };
  for (const auto& id : args.redo) {
    Status s = procedure.redo(id);
    if (!s) return failed_run(s.error(), exit_code_for(s.error()));
  }
  if (procedure.resumed() && tty)
    std::cerr << fmt::format("resuming session {}: {} of {} steps done\n", options.session_dir,
                             procedure.steps_done(), procedure.plan().steps.size());
  // What the plan can achieve, before anything is captured (docs/plan.md, the plan advisor).
  if (!procedure.steps_to_capture().empty()) {
    const AdvisorInputs advisor =
        advisor_inputs_from(procedure.session().data(), procedure.source().channels().mag);
    const PredictedAdvice advice = predicted_advice(procedure.plan(), advisor);
    if (tty) std::cerr << advice.summary << "\n";
    for (const std::string& line : advice.warnings) std::cerr << "gyrocal: note: " << line << "\n";
  }
  for (const size_t index : procedure.steps_to_capture()) {
    const Step& step = procedure.plan().steps[index];
    if (step.role == StepRole::kStatic && step.duration_s < 3 * 3600)
      std::cerr << fmt::format(
          "gyrocal: note: static step {} lasts {:.2g} h; noise-model fits (bias instability, "
          "rate random walk) usually want 3 h or more\n",
          step.id, step.duration_s / 3600);
  }
  std::vector<std::string> failed;
  const bool live = procedure.source().traits().live;
  bool input_ended = false;  // no more lines on standard input: every step starts at once
  for (const size_t index : procedure.steps_to_capture()) {
    const Step& step = procedure.plan().steps[index];
    if (live) {
      Status placed = wait_for_placement(procedure, index, args.auto_start, input_ended);
      if (!placed) return failed_run(placed.error(), exit_code_for(placed.error()));
    }
    auto record = procedure.capture(index, progress);
    if (tty) std::cerr << "\r\033[K";
    if (!record) {
      Error e = record.error();
      if (e.code == ErrorCode::kInterrupted)
        e.message += fmt::format(
            "; the session keeps its {} steps done: gyrocal run --session {} "
            "resumes",
            procedure.steps_done(), options.session_dir);
      return failed_run(e, exit_code_for(e));
    }
    if (tty)
      std::cerr << fmt::format("[{}/{}] ", index + 1, procedure.plan().steps.size())
                << format_step_line(*record, step) << "\n";
    // Warnings and failures are messages: always on standard error, terminal or not.
    for (const std::string& note : record->source_notes)
      std::cerr << "gyrocal: step " << step.id << ": note: " << note << "\n";
    for (const std::string& problem : record->checks->problems())
      std::cerr << "gyrocal: step " << step.id << ": " << problem << "\n";
    if (record->status == StepStatus::kFailed) failed.push_back(step.id);
  }
  auto report = procedure.fit(args.fit.fit_method(), args.fit.fit_loss());
  if (!report) {
    // Without its failed steps the plan may not determine the fit: that is the steps' fault.
    if (!failed.empty()) {
      const int code = failed_run(report.error(), kExitUntrustworthy);
      std::cerr << "gyrocal: " << failed.size() << " step(s) failed their checks; redo them:";
      for (const auto& id : failed) std::cerr << " --redo " << id;
      std::cerr << "\n";
      return code;
    }
    return failed_run(report.error(), exit_code_for(report.error()));
  }
  for (const std::string& line :
       achieved_warnings(procedure.session().data(), report->params, report->std))
    std::cerr << "gyrocal: warning: " << line << "\n";
  return report_fit(*report, procedure.session().data(), args.json);
}

int command_fit(const std::string& dir, const FitChoice& choice, bool json) {
  auto session = SessionStore::open(dir);
  if (!session)
    return json ? fail_json(session.error(), nullptr, exit_code_for(session.error()))
                : fail(session.error());
  auto report = fit_session(*session, choice.fit_method(), choice.fit_loss());
  if (!report)
    return json ? fail_json(report.error(), &session->data(), exit_code_for(report.error()))
                : fail(report.error());
  return report_fit(*report, session->data(), json);
}

int command_export(const std::string& dir, const std::string& format, const std::string& output) {
  auto session = SessionStore::open(dir);
  if (!session) return fail(session.error());
  auto fit = fit_from_json(session->data().fit);
  if (!fit) return fail(fit.error());
  if (!fit->json.value("verdict", nlohmann::json::object()).value("accepted", false))
    std::cerr
        << "gyrocal: warning: exporting a fit that is not trustworthy (see `gyrocal fit --session "
        << dir << "`)\n";
  auto text = export_text(*session, format);
  if (!text) return fail(text.error());
  if (output.empty() || output == "-") {
    std::cout << *text;
    return kExitOk;
  }
  Status written = write_file_atomic(output, *text);
  if (!written) return fail(written.error());
  std::cerr << "wrote " << output << "\n";
  return kExitOk;
}

struct NoiseArgs {
  std::string file;
  std::optional<double> rate_hz;
  std::string taus = "octave";
  bool json = false;
  std::string kalibr;
  std::string plot;  // an SVG of the Allan deviation
  bool no_terms = false;
};

int command_noise(const NoiseArgs& args) {
  auto analysed = analyse_noise_file(args.file, args.rate_hz, args.taus, !args.no_terms);
  if (!analysed) return fail(analysed.error(), args.json);
  const NoiseReport& report = *analysed;
  if (!args.kalibr.empty()) {
    Status written = write_file_atomic(args.kalibr, kalibr_imu_yaml(report));
    if (!written) return fail(written.error(), args.json);
  }
  if (!args.plot.empty()) {
    auto svg = gnuplot_svg(allan_script(
        args.file + ": overlapping Allan deviation, 68 % band, fitted terms", report.axes));
    if (!svg) return fail(svg.error(), args.json);
    Status written =
        write_file_atomic(args.plot, "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n" + *svg);
    if (!written) return fail(written.error(), args.json);
  }
  if (args.json)
    std::cout << json_text(noise_to_json(report));
  else
    std::cout << noise_to_text(report);
  return kExitOk;
}

int command_wizard(const WizardOptions& options) {
  if (!::isatty(STDIN_FILENO) || !::isatty(STDOUT_FILENO)) {
    std::cerr << "gyrocal: wizard: standard input or output is not a terminal: running the plan "
                 "as `gyrocal run` does\n";
    RunArgs run;
    run.procedure = options.procedure;
    run.rpm = options.procedure.operator_rpm;
    return command_run(run);
  }
  auto terminal = open_ncurses_terminal();
  if (!terminal) return fail(terminal.error());
  auto code = run_wizard(options, **terminal);
  terminal->reset();  // the terminal restored before anything is printed
  if (!code) return fail(code.error());
  if (const int interrupted = interrupted_exit_code()) {
    std::cerr << "gyrocal: wizard interrupted (" << strsignal(interrupting_signal())
              << "); the session is saved: gyrocal wizard --session "
              << options.procedure.session_dir << " resumes\n";
    return interrupted;
  }
  return *code;
}

int command_plan_show(const std::string& plan_arg) {
  auto plan = load_plan(plan_arg);
  if (!plan) return fail(plan.error());
  std::cout << plan_to_toml(*plan);
  return kExitOk;
}

}  // namespace

namespace {
int run_commands(int argc, char** argv);
}

// The edge: nothing that escapes a command may end the process with an uncaught exception.
int run_cli(int argc, char** argv) {
  const bool json = json_requested(argc, argv);
  try {
    return run_commands(argc, argv);
  } catch (const std::bad_alloc&) {
    return fail(io_error("out of memory"), json);
  } catch (const std::exception& e) {
    return fail(io_error(e.what()), json);
  }
}

namespace {
int run_commands(int argc, char** argv) {
  CLI::App app{"gyrocal: calibrate a 3-axis gyroscope on a turntable"};
  app.set_version_flag("--version", std::string("gyrocal ") + GYROCAL_VERSION);
  app.require_subcommand(1);

  RunArgs run;
  auto* run_cmd =
      app.add_subcommand("run", "capture every step of the plan (resuming a session), then fit");
  run_cmd->add_option("--source", run.procedure.source,
                      "source spec: " + source_usage() + " (new session: sim)");
  run_cmd->add_option("--plan", run.procedure.plan,
                      "plan file, or 'default' (new session: default)");
  run_cmd
      ->add_option("--session", run.procedure.session_dir, "session directory, created or resumed")
      ->capture_default_str();
  run_cmd->add_option("--rpm", run.rpm,
                      "turntable speed measured by the operator (tachometer), rpm");
  run_cmd->add_option("--redo", run.redo, "capture this step again (repeatable)");
  run_cmd->add_flag("--json", run.json, "print the fit as JSON (docs/json.md)");
  run_cmd->add_flag("--auto", run.auto_start,
                    "a live device: start each step when the pose and the rate are right, not "
                    "on a line of standard input");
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

  NoiseArgs noise;
  auto* noise_cmd =
      app.add_subcommand("noise", "Allan deviation and noise terms of a rate log (the IMU still)");
  noise_cmd->add_option("file", noise.file, "CSV with gx,gy,gz (and t, unless --rate is given)")
      ->required();
  noise_cmd->add_option("--rate", noise.rate_hz, "sample rate, Hz (default: from the t column)");
  noise_cmd
      ->add_option("--taus", noise.taus,
                   "octave, decade, all, or a list of taus in seconds: 0.1,1,10")
      ->capture_default_str();
  noise_cmd->add_flag("--json", noise.json, "print JSON (docs/noise.md)");
  auto* kalibr =
      noise_cmd->add_option("--kalibr", noise.kalibr, "also write a Kalibr imu.yaml here");
  noise_cmd->add_option("--plot", noise.plot, "also draw the Allan deviation into this SVG file");
  noise_cmd
      ->add_flag("--no-terms", noise.no_terms,
                 "the Allan deviation alone: no noise terms fitted (their bootstrap takes most of "
                 "the time)")
      ->excludes(kalibr);

  std::string report_session, report_output = "report.html";
  auto* report_cmd = app.add_subcommand(
      "report", "a calibration report with plots, one HTML file (docs/report.md)");
  report_cmd->add_option("--session", report_session, "session directory (fitted)")->required();
  report_cmd->add_option("-o,--output", report_output, "the HTML file to write")
      ->capture_default_str();

  WizardOptions wizard;
  auto* wizard_cmd = app.add_subcommand(
      "wizard", "the operator's guided procedure on a terminal (docs/wizard.md)");
  wizard_cmd->add_option("--source", wizard.procedure.source,
                         source_usage() + "; default: the simulated bench, paced in real time");
  wizard_cmd->add_option("--plan", wizard.procedure.plan, "plan file, or 'default'");
  wizard_cmd
      ->add_option("--session", wizard.procedure.session_dir,
                   "session directory (created, or resumed)")
      ->capture_default_str();
  wizard_cmd->add_option("--rpm", wizard.procedure.operator_rpm,
                         "a tachometer reading, used without a magnetometer");
  wizard_cmd->add_flag("--auto", wizard.auto_start,
                       "start each step by itself: on sim and replay as soon as the previous one "
                       "is stored, on a live device when the cube is placed and the platter "
                       "settled");
  wizard_cmd->add_flag("--fast", wizard.fast,
                       "the simulated bench twenty times faster than real time (demos, tests)");

  std::string plan_arg = "default";
  auto* plan_cmd = app.add_subcommand("plan", "plans");
  plan_cmd->require_subcommand(1);
  auto* plan_show = plan_cmd->add_subcommand("show", "print a plan as a TOML file to edit");
  plan_show->add_option("--plan", plan_arg, "plan file, or 'default'")->capture_default_str();
  auto add_noise_options = [](CLI::App* cmd, NoiseChoice& noise) {
    cmd->add_option("--noise", noise.noise_dps, "per-sample rate noise std, °/s (with --rate)");
    cmd->add_option("--rate", noise.rate_hz, "the sample rate of --noise, Hz");
    cmd->add_option("--density", noise.density, "a datasheet's rate noise density, °/s/√Hz");
    cmd->add_option("--session", noise.session_dir, "a session's measured noise and placement");
    cmd->add_option("--placement-deg", noise.placement_deg,
                    "the fixture's placement error, ° (one σ)");
  };
  PlanCheckArgs plan_check;
  auto* plan_check_cmd = plan_cmd->add_subcommand(
      "check", "predict every parameter's standard error before capturing (docs/plan.md)");
  plan_check_cmd->add_option("--plan", plan_check.plan, "plan file, or 'default'")
      ->capture_default_str();
  add_noise_options(plan_check_cmd, plan_check.noise);
  plan_check_cmd->add_flag("--json", plan_check.json, "print JSON");
  PlanSuggestArgs plan_suggest;
  auto* plan_suggest_cmd = plan_cmd->add_subcommand(
      "suggest", "propose a plan for a time budget, printed as a plan file");
  plan_suggest_cmd
      ->add_option("--budget", plan_suggest.budget_min, "minutes at the bench, placing included")
      ->required();
  plan_suggest_cmd
      ->add_option("--placements", plan_suggest.placements,
                   "what the fixture can do: seed,flipped,static")
      ->capture_default_str();
  plan_suggest_cmd->add_option("--step-s", plan_suggest.step_s, "each step's capture, s")
      ->capture_default_str();
  plan_suggest_cmd->add_option("--setup-s", plan_suggest.setup_s, "time to place the cube, s")
      ->capture_default_str();
  plan_suggest_cmd
      ->add_option("--plan", plan_suggest.plan, "the plan whose turntable and tolerances to keep")
      ->capture_default_str();
  add_noise_options(plan_suggest_cmd, plan_suggest.noise);

  RecordArgs record;
  auto* record_cmd = app.add_subcommand(
      "record", "write what a source delivers as a replay CSV file (docs/csv.md)");
  record_cmd->add_option("--source", record.source, "source spec: " + source_usage())
      ->capture_default_str();
  record_cmd->add_option("--duration", record.duration_s,
                         "seconds to record (a live device needs it; sim and replay: the step's)");
  record_cmd->add_option("-o,--output", record.output, "the CSV file to write")->required();
  record_cmd->add_option("--plan", record.plan, "sim and replay: the plan whose step to record")
      ->capture_default_str();
  record_cmd->add_option("--step", record.step, "sim and replay: the step (default: the first)");

  CaptureArgs capture;
  auto* capture_cmd = app.add_subcommand(
      "capture", "capture one step of a session and exit (a fixture that places the IMU itself)");
  capture_cmd->add_option("--session", capture.procedure.session_dir, "session directory")
      ->required();
  capture_cmd->add_option("--step", capture.step, "the step's id")->required();
  capture_cmd->add_option("--source", capture.procedure.source, "source spec (new session: sim)");
  capture_cmd->add_option("--plan", capture.procedure.plan, "plan file (new session: default)");
  capture_cmd->add_option("--rpm", capture.procedure.operator_rpm, "a tachometer reading, rpm");
  capture_cmd->add_flag("--json", capture.json, "print the step's record as JSON");

  bool devices_json = false;
  auto* devices_cmd =
      app.add_subcommand("devices", "list the HID devices and serial ports (docs/devices.md)");
  devices_cmd->add_flag("--json", devices_json, "print JSON");

  auto* hid_cmd = app.add_subcommand("hid", "check a HID report descriptor before plugging in");
  hid_cmd->require_subcommand(1);
  std::string describe_path;
  auto* hid_describe = hid_cmd->add_subcommand(
      "describe", "print the fields a report descriptor declares and what gyrocal reads of them");
  hid_describe->add_option("descriptor", describe_path, "the descriptor: binary or hex text")
      ->required();
  HidDecodeArgs decode;
  auto* hid_decode = hid_cmd->add_subcommand(
      "decode", "decode input reports (hex text, one a line) into replay CSV on standard output");
  hid_decode->add_option("descriptor", decode.descriptor, "the descriptor: binary or hex text");
  hid_decode->add_option("reports", decode.reports, "the reports (default: standard input)");
  hid_decode->add_option("--layout", decode.layout, "a vendor layout file instead of a descriptor");
  hid_decode->add_option("--rate", decode.rate_hz, "the t column's rate, Hz")
      ->capture_default_str();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (!json_requested(argc, argv)) {
      const int code = app.exit(e);
      return code == 0 ? kExitOk : kExitBadInput;
    }
    // --help or --version with --json: the text on standard error, the document on standard
    // output; a usage error as an error document.
    std::ostringstream text;
    const int code = app.exit(e, text, text);
    std::cerr << text.str();
    if (code == 0) {
      std::cout << json_text({{"help", text.str()}});
      return kExitOk;
    }
    std::cout << json_text(error_to_json(bad_input(e.what())));
    return kExitBadInput;
  }
  if (run_cmd->parsed()) return command_run(run);
  if (wizard_cmd->parsed()) return command_wizard(wizard);
  if (fit_cmd->parsed()) return command_fit(fit_session_dir, fit_choice, fit_json);
  if (export_cmd->parsed()) return command_export(export_session, export_format, export_output);
  if (plan_show->parsed()) return command_plan_show(plan_arg);
  if (plan_check_cmd->parsed()) return command_plan_check(plan_check);
  if (plan_suggest_cmd->parsed()) return command_plan_suggest(plan_suggest);
  if (noise_cmd->parsed()) return command_noise(noise);
  if (report_cmd->parsed()) return command_report(report_session, report_output);
  if (record_cmd->parsed()) return command_record(record);
  if (capture_cmd->parsed()) return command_capture(capture);
  if (devices_cmd->parsed()) return command_devices(devices_json);
  if (hid_describe->parsed()) return command_hid_describe(describe_path);
  if (hid_decode->parsed()) {
    // With --layout the one positional is the reports file.
    if (!decode.layout.empty() && !decode.descriptor.empty() && decode.reports.empty())
      std::swap(decode.descriptor, decode.reports);
    return command_hid_decode(decode);
  }
  return kExitBadInput;
}

}  // namespace

}  // namespace gyrocal
