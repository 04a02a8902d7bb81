#include "app/commands/capture_commands.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <filesystem>
#include <iostream>
#include <memory>

#include "app/exit/exit_code.hpp"
#include "app/exit/interrupt.hpp"
#include "app/procedure/text_report.hpp"
#include "core/base/text.hpp"
#include "io/formats/csv_writer.hpp"
#include "io/formats/json_text.hpp"
#include "io/formats/plan_file.hpp"
#include "io/sources/source.hpp"

namespace gyrocal {

namespace {

Result<size_t> step_index(const Plan& plan, const std::string& id) {
  std::string ids;
  for (size_t i = 0; i < plan.steps.size(); ++i) {
    if (plan.steps[i].id == id) return i;
    ids += (i ? ", " : "") + plan.steps[i].id;
  }
  return bad_input(fmt::format("no step '{}' in the plan (its steps: {})", id, ids));
}

}  // namespace

namespace {

// The source made ready: a live device as it is, sim and replay placed on the step to record.
Status prepare_record_source(Source& s, const RecordArgs& args) {
  const bool live = s.traits().live;
  if (live ? !(args.duration_s > 0) : args.duration_s < 0)
    return bad_input(live ? "record on a live device needs --duration S (seconds)"
                          : "--duration must not be negative");
  if (live) return ok_status();
  // Sim and replay deliver steps: record one, for its own length unless --duration cuts it.
  auto plan = load_plan(args.plan);
  if (!plan) return plan.error();
  auto index = args.step.empty() ? Result<size_t>(size_t{0}) : step_index(*plan, args.step);
  if (!index) return index.error();
  return s.begin_step(*plan, plan->steps[*index]);
}

Status open_record_file(SampleCsvWriter& writer, const std::string& output,
                        const Channels& channels) {
  if (const auto parent = std::filesystem::path(output).parent_path(); !parent.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(parent, ec);
    if (ec) return io_error(fmt::format("cannot create {}: {}", parent.string(), ec.message()));
  }
  return writer.open(output, channels);
}

struct Recorded {
  int64_t samples = 0;
  double elapsed_s = 0;
  std::optional<Error> stopped_by;  // the source's error that ended it early
};

// Samples from the source into the file until the step or --duration ends, a signal arrives
// or the source fails, with a progress line on a terminal.
Result<Recorded> record_samples(Source& s, SampleCsvWriter& writer, double duration_s) {
  const bool tty = ::isatty(STDERR_FILENO);
  std::vector<Sample> buffer(4096);
  Recorded r;
  double t0 = 0;
  auto last_progress = std::chrono::steady_clock::now();
  for (bool done = false; !done && !interrupting_signal();) {
    auto got = s.read(buffer, std::chrono::milliseconds(100));
    if (!got) {
      r.stopped_by = got.error();
      break;
    }
    if (got->step_ended) break;
    for (size_t i = 0; i < got->samples; ++i) {
      if (r.samples == 0) t0 = buffer[i].t_s;
      r.elapsed_s = buffer[i].t_s - t0;
      if (duration_s > 0 && r.elapsed_s >= duration_s) {
        done = true;
        break;
      }
      GYROCAL_TRY(writer.write(buffer[i]));
      ++r.samples;
    }
    if (tty && std::chrono::steady_clock::now() - last_progress > std::chrono::milliseconds(250)) {
      last_progress = std::chrono::steady_clock::now();
      std::cerr << fmt::format("\rrecording {:.1f}{} s, {} samples\033[K", r.elapsed_s,
                               duration_s > 0 ? fmt::format(" / {:.1f}", duration_s) : "",
                               r.samples)
                << std::flush;
    }
  }
  if (tty) std::cerr << "\r\033[K";
  return r;
}

}  // namespace

int command_record(const RecordArgs& args) {
  if (args.output.empty()) return fail(bad_input("record needs -o FILE.csv"));
  auto source = open_source(args.source);
  if (!source) return fail(source.error());
  Source& s = **source;
  Status prepared = prepare_record_source(s, args);
  if (!prepared) return fail(prepared.error());
  SampleCsvWriter writer;
  Status opened = open_record_file(writer, args.output, s.channels());
  if (!opened) return fail(opened.error());
  catch_interrupts();
  auto recorded = record_samples(s, writer, args.duration_s);
  if (!recorded) return fail(recorded.error());
  // What was recorded is kept whatever stopped it: an unplugged device or Ctrl-C loses nothing.
  const std::optional<Error>& stopped_by = recorded->stopped_by;
  if (recorded->samples == 0) {
    writer.abandon();
    return fail(stopped_by ? *stopped_by
                           : Error{ErrorCode::kDevice, s.spec() + " delivered no sample"});
  }
  Status committed = writer.commit();
  if (!committed) return fail(committed.error());
  s.close();
  std::cerr << fmt::format("wrote {}: {} samples over {:.2f} s from {}\n", args.output,
                           recorded->samples, recorded->elapsed_s, s.spec());
  for (const std::string& note : s.step_notes()) std::cerr << "gyrocal: note: " << note << "\n";
  if (stopped_by) {
    std::cerr << "gyrocal: error: " << stopped_by->message << " (the samples before it are in "
              << args.output << ")\n";
    return kExitFailure;
  }
  if (const int code = interrupted_exit_code()) return code;
  return kExitOk;
}

int command_capture(const CaptureArgs& args) {
  catch_interrupts();  // the step in progress is discarded, the session kept
  ProcedureOptions options = args.procedure;
  options.measure_recordings_first = false;  // one step is captured: it alone is read
  options.complete = args.complete;
  auto opened = Procedure::open(options);
  if (!opened) return fail(opened.error(), args.json);
  Procedure& procedure = *opened;
  for (const std::string& note : procedure.notes()) std::cerr << "gyrocal: note: " << note << "\n";
  if (args.complete) {
    auto extension = procedure.complete_plan();
    if (!extension) return fail(extension.error(), args.json);
    std::cerr << (extension->step_ids.empty()
                      ? "gyrocal: note: --complete: nothing to add: the plan reaches every "
                        "tolerance it can\n"
                      : "gyrocal: note: --complete: added to the session's plan: " +
                            joined(extension->step_ids, " ") + ": " + extension->why + "\n");
    if (args.step.empty()) {
      if (args.json)
        std::cout << json_text(nlohmann::json{{"added_steps", extension->step_ids},
                                              {"why", extension->why},
                                              {"steps", procedure.plan().steps.size()}});
      return kExitOk;
    }
  }
  if (args.step.empty())
    return fail(bad_input("capture needs --step STEP (or --complete alone to extend the plan)"),
                args.json);
  auto index = step_index(procedure.plan(), args.step);
  if (!index) return fail(index.error(), args.json);
  const Step& step = procedure.plan().steps[*index];
  const bool tty = ::isatty(STDERR_FILENO);
  ProgressFn progress;
  if (tty)
    progress = [](const StepProgress& p) {
      std::cerr << fmt::format("\r{} {:6.1f} / {:.1f} s  {} samples {}\033[K", p.step->id,
                               p.elapsed_s, p.duration_s, p.samples, p.waiting)
                << std::flush;
    };
  auto record = procedure.capture(*index, progress);
  if (tty) std::cerr << "\r\033[K";
  if (!record) {
    Error e = record.error();
    if (e.code == ErrorCode::kInterrupted)
      e.message += "; the session is kept: capture the step again to retry";
    return fail(e, args.json);
  }
  for (const std::string& note : record->source_notes)
    std::cerr << "gyrocal: step " << step.id << ": note: " << note << "\n";
  for (const std::string& problem : record->checks->problems())
    std::cerr << "gyrocal: step " << step.id << ": " << problem << "\n";
  if (args.json) {
    nlohmann::json out = {{"step", step.id},
                          {"status", to_string(record->status)},
                          {"capture", to_json(record->capture)},
                          {"checks", to_json(*record->checks)},
                          {"steps_done", procedure.steps_done()},
                          {"steps", procedure.plan().steps.size()}};
    std::cout << json_text(out);
  } else {
    std::cout << format_step_line(*record, step) << "\n";
  }
  std::cout.flush();
  return record->status == StepStatus::kFailed ? kExitUntrustworthy : kExitOk;
}

void add_record_command(CLI::App& app, int& exit_code) {
  auto record = std::make_shared<RecordArgs>();
  auto* cmd = app.add_subcommand("record",
                                 "write what a source delivers as a replay CSV file (docs/csv.md)");
  cmd->add_option("--source", record->source, "source spec: " + source_usage())
      ->capture_default_str();
  cmd->add_option("--duration", record->duration_s,
                  "seconds to record (a live device needs it; sim and replay: the step's)");
  cmd->add_option("-o,--output", record->output, "the CSV file to write")->required();
  cmd->add_option("--plan", record->plan, "sim and replay: the plan whose step to record")
      ->capture_default_str();
  cmd->add_option("--step", record->step, "sim and replay: the step (default: the first)");
  cmd->callback([record, &exit_code] { exit_code = command_record(*record); });
}

void add_capture_command(CLI::App& app, int& exit_code) {
  auto capture = std::make_shared<CaptureArgs>();
  auto* cmd = app.add_subcommand(
      "capture", "capture one step of a session and exit (a fixture that places the IMU itself)");
  cmd->add_option("--session", capture->procedure.session_dir, "session directory")->required();
  cmd->add_option("--step", capture->step, "the step's id (required unless --complete)");
  cmd->add_flag("--complete", capture->complete,
                "first add the plan advisor's steps to the session's plan when it cannot reach "
                "a tolerance (alone: add them and exit)");
  cmd->add_option("--source", capture->procedure.source, "source spec (new session: sim)");
  cmd->add_option("--plan", capture->procedure.plan, "plan file (new session: default)");
  cmd->add_option("--rpm", capture->procedure.operator_rpm, "a tachometer reading, rpm");
  cmd->add_flag("--json", capture->json, "print the step's record as JSON");
  cmd->callback([capture, &exit_code] { exit_code = command_capture(*capture); });
}

}  // namespace gyrocal
