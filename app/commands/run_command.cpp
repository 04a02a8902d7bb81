#include "app/commands/run_command.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <iostream>
#include <memory>

#include "app/commands/history_command.hpp"
#include "app/exit/exit_code.hpp"
#include "app/exit/interrupt.hpp"
#include "app/procedure/noise_analysis.hpp"
#include "app/procedure/placement_monitor.hpp"
#include "app/procedure/plan_advice.hpp"
#include "app/procedure/text_report.hpp"
#include "app/wizard/wizard_view.hpp"
#include "core/base/text.hpp"
#include "core/noise/noise_terms.hpp"
#include "io/sources/source.hpp"
#include "io/sources/source_spec.hpp"

namespace gyrocal {

namespace {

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

// The plan completed by the advisor, said on standard error: what was added and why. Whether
// steps were added.
Result<bool> complete_plan(Procedure& procedure) {
  auto extension = procedure.complete_plan();
  if (!extension) return extension.error();
  if (extension->step_ids.empty()) {
    std::cerr << "gyrocal: note: --complete: plan '" << procedure.plan().name
              << "' reaches every tolerance it can; nothing added\n";
    return false;
  }
  std::cerr << "gyrocal: note: --complete: the session's plan now has steps "
            << joined(extension->step_ids) << ": " << extension->why << "\n";
  return true;
}

// One run over an opened procedure: what it says before capturing, the captures, the fit.
class Run {
 public:
  Run(const RunArgs& args, Procedure& procedure, ProgressFn progress, bool tty)
      : args_(args), procedure_(procedure), progress_(std::move(progress)), tty_(tty) {}

  int failed(const Error& e, int exit_code) const {
    return fail_fit(e, &procedure_.session().data(), args_.json, exit_code);
  }

  // The session resumed, what the plan can achieve before anything is captured (docs/plan.md,
  // the plan advisor), and static steps too short for a noise model.
  void announce() const {
    if (procedure_.resumed() && tty_)
      std::cerr << fmt::format("resuming session {}: {} of {} steps done\n",
                               args_.procedure.session_dir, procedure_.steps_done(),
                               procedure_.plan().steps.size());
    if (procedure_.steps_to_capture().empty()) return;
    const AdvisorInputs advisor =
        advisor_inputs_from(procedure_.session().data(), procedure_.source().channels().mag);
    const PredictedAdvice advice = predicted_advice(procedure_.plan(), advisor);
    if (tty_) std::cerr << advice.summary << "\n";
    for (const std::string& line : advice.warnings) std::cerr << "gyrocal: note: " << line << "\n";
    // The longest static step is the noise analysis's record: a note on it alone, where it is
    // long enough to be analysed (the short still poses for the bias and the accelerometer are
    // not meant as one).
    const Step* longest = nullptr;
    for (const size_t index : procedure_.steps_to_capture()) {
      const Step& step = procedure_.plan().steps[index];
      if (step.role == StepRole::kStatic && step.duration_s >= kNoiseStepMinS &&
          (!longest || step.duration_s > longest->duration_s))
        longest = &step;
    }
    if (longest)
      if (const std::string short_record = short_record_warning(longest->duration_s);
          !short_record.empty())
        std::cerr << "gyrocal: note: static step " << longest->id << " " << short_record << "\n";
  }

  // Every step still to capture; the ids of those that failed their checks.
  Result<std::vector<std::string>> capture_all() {
    std::vector<std::string> failed;
    const bool live = procedure_.source().traits().live;
    bool input_ended = false;  // no more lines on standard input: every step starts at once
    for (const size_t index : procedure_.steps_to_capture()) {
      const Step& step = procedure_.plan().steps[index];
      if (live) {
        GYROCAL_TRY(wait_for_placement(procedure_, index, args_.auto_start, input_ended));
      }
      auto record = procedure_.capture(index, progress_);
      if (tty_) std::cerr << "\r\033[K";
      if (!record) return resumable(record.error());
      if (tty_)
        std::cerr << fmt::format("[{}/{}] ", index + 1, procedure_.plan().steps.size())
                  << format_step_line(*record, step) << "\n";
      // Warnings and failures are messages: always on standard error, terminal or not.
      for (const std::string& note : record->source_notes)
        std::cerr << "gyrocal: step " << step.id << ": note: " << note << "\n";
      for (const std::string& problem : record->checks->problems())
        std::cerr << "gyrocal: step " << step.id << ": " << problem << "\n";
      if (record->status == StepStatus::kFailed) failed.push_back(step.id);
    }
    return failed;
  }

  Result<FitReport> fit() const {
    return procedure_.fit(args_.fit.fit_method(), args_.fit.fit_loss());
  }

  // The fit printed (or why there is none) and the exit code it means.
  int finish(const Result<FitReport>& report, const std::vector<std::string>& failed_steps) const {
    if (!report) {
      const int code = failed(report.error(), exit_code_for(report.error()));
      if (!failed_steps.empty()) {
        std::cerr << "gyrocal: " << failed_steps.size()
                  << " step(s) failed their checks; redo them:";
        for (const auto& id : failed_steps) std::cerr << " --redo " << id;
        std::cerr << "\n";
      }
      return code;
    }
    // A trustworthy calibration goes into the device's history; a history that cannot be
    // written loses only itself.
    if (report->verdict.accepted)
      if (const std::string note =
              record_history(args_.history, history_entry(procedure_.session(), *report, "run", ""),
                             procedure_.session());
          !note.empty())
        std::cerr << "gyrocal: note: " << note << "\n";
    return print_fit(*report, procedure_.session().data(), args_.json);
  }

 private:
  // An interrupted capture says how to go on: the session keeps what was done.
  Error resumable(Error e) const {
    if (e.code == ErrorCode::kInterrupted)
      e.message += fmt::format(
          "; the session keeps its {} steps done: gyrocal run --session {} "
          "resumes",
          procedure_.steps_done(), args_.procedure.session_dir);
    return e;
  }

  const RunArgs& args_;
  Procedure& procedure_;
  ProgressFn progress_;
  bool tty_;  // standard error is a terminal: progress lines redrawn in place
};

// The source spec with --segments as its segments= option: only a log source has steps to set.
Result<std::string> with_segments(const std::optional<std::string>& source,
                                  const std::string& segments) {
  auto spec = parse_source_spec(source.value_or(""));
  if (!source || !spec || spec->kind != "log")
    return bad_input("--segments sets the steps of one recording: it goes with --source log:FILE");
  spec->options["segments"] = segments;
  return spec->to_string();
}

}  // namespace

int command_run(const RunArgs& args) {
  // Ctrl-C, SIGTERM and SIGHUP stop the step in progress within a poll, keeping the session.
  catch_interrupts();
  ProcedureOptions options = args.procedure;
  options.operator_rpm = args.rpm;
  options.complete = args.complete;
  if (!args.segments.empty()) {
    auto spec = with_segments(options.source, args.segments);
    if (!spec) return fail_fit(spec.error(), nullptr, args.json);
    options.source = *spec;
  }
  const bool tty = ::isatty(STDERR_FILENO);
  const ProgressFn progress = tty ? ProgressFn(print_progress) : ProgressFn();
  auto opened = Procedure::open(options, progress);
  if (tty) std::cerr << "\r\033[K";
  if (!opened) return fail_fit(opened.error(), nullptr, args.json);
  Procedure& procedure = *opened;
  for (const std::string& note : procedure.notes()) std::cerr << "gyrocal: note: " << note << "\n";
  Run run(args, procedure, progress, tty);
  for (const auto& id : args.redo) {
    Status s = procedure.redo(id);
    if (!s) return run.failed(s.error(), exit_code_for(s.error()));
  }
  if (args.complete) {
    auto completed = complete_plan(procedure);
    if (!completed) return run.failed(completed.error(), exit_code_for(completed.error()));
  }
  run.announce();
  auto failed_steps = run.capture_all();
  if (!failed_steps) return run.failed(failed_steps.error(), exit_code_for(failed_steps.error()));
  auto report = run.fit();
  if (args.complete && report && !report->verdict.precise) {
    // Once more with what the steps measured: a fit still beyond a tolerance gets the steps the
    // measured noise and placement call for, captured now and fitted again.
    auto completed = complete_plan(procedure);
    if (!completed) return run.failed(completed.error(), exit_code_for(completed.error()));
    if (*completed) {
      auto more = run.capture_all();
      if (!more) return run.failed(more.error(), exit_code_for(more.error()));
      failed_steps->insert(failed_steps->end(), more->begin(), more->end());
      report = run.fit();
    }
  }
  return run.finish(report, *failed_steps);
}

void add_run_command(CLI::App& app, int& exit_code) {
  auto run = std::make_shared<RunArgs>();
  auto* cmd =
      app.add_subcommand("run", "capture every step of the plan (resuming a session), then fit");
  cmd->add_option("--source", run->procedure.source,
                  "source spec: " + source_usage() + " (new session: sim)");
  cmd->add_option("--plan", run->procedure.plan,
                  "plan file, or a built-in plan: default or seed (new session: default)");
  cmd->add_option("--session", run->procedure.session_dir, "session directory, created or resumed")
      ->capture_default_str();
  cmd->add_option("--rpm", run->rpm, "turntable speed measured by the operator (tachometer), rpm");
  cmd->add_option("--redo", run->redo, "capture this step again (repeatable)");
  cmd->add_flag("--json", run->json, "print the fit as JSON (docs/json.md)");
  cmd->add_flag("--auto", run->auto_start,
                "a live device: start each step when the pose and the rate are right, not "
                "on a line of standard input");
  cmd->add_flag("--complete", run->complete,
                "add the plan advisor's steps when the plan cannot reach a tolerance (before "
                "capturing, and once more after a fit beyond one); stored in the session");
  cmd->add_option("--segments", run->segments,
                  "a log source: each step's start_s and end_s in the recording, set by hand "
                  "(a CSV step,start_s,end_s; docs/logs.md)");
  add_fit_options(cmd, run->fit);
  add_history_options(cmd, run->history);
  cmd->callback([run, &exit_code] { exit_code = command_run(*run); });
}

}  // namespace gyrocal
