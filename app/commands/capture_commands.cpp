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
#include "io/logs/mcap_writer.hpp"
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

// The file `record` writes: gyrocal's CSV (docs/csv.md) or a ROS 2 MCAP (docs/logs.md).
class RecordFile {
 public:
  virtual ~RecordFile() = default;
  virtual Status open(const std::string& path, const Channels& channels) = 0;
  virtual Status write(const Sample& s) = 0;
  virtual Status commit() = 0;
  virtual void abandon() = 0;
};

template <class Writer>
class RecordFileOf final : public RecordFile {
 public:
  Status open(const std::string& path, const Channels& channels) override {
    return writer_.open(path, channels);
  }
  Status write(const Sample& s) override { return writer_.write(s); }
  Status commit() override { return writer_.commit(); }
  void abandon() override { writer_.abandon(); }

 private:
  Writer writer_;
};

bool ends_with(const std::string& text, const std::string& end) {
  return text.size() >= end.size() && text.compare(text.size() - end.size(), end.size(), end) == 0;
}

Result<std::unique_ptr<RecordFile>> record_file_for(const RecordArgs& args) {
  const std::string format = !args.format.empty()              ? args.format
                             : ends_with(args.output, ".mcap") ? "mcap"
                                                               : "csv";
  if (format == "csv") return std::unique_ptr<RecordFile>(new RecordFileOf<SampleCsvWriter>());
  if (format == "mcap") return std::unique_ptr<RecordFile>(new RecordFileOf<McapSampleWriter>());
  return bad_input("--format must be csv or mcap, not '" + format + "'");
}

// What `record` takes from the source: a live device for --duration; a recording of the whole
// bench (a log) as it is; one step of a plan (sim, replay); or the plan's every step, one after
// another, with the handling between them where the source simulates it (sim).
struct RecordPlan {
  std::optional<Plan> plan;
  std::vector<size_t> steps;  // none: the source is read as it is
};

Result<RecordPlan> plan_record(Source& s, const RecordArgs& args) {
  const SourceTraits traits = s.traits();
  if (traits.live ? !(args.duration_s > 0) : args.duration_s < 0)
    return bad_input(traits.live ? "record on a live device needs --duration S (seconds)"
                                 : "--duration must not be negative");
  RecordPlan r;
  if (traits.live || (traits.one_recording && args.step.empty())) return r;
  auto plan = load_plan(args.plan);
  if (!plan) return plan.error();
  r.plan = std::move(*plan);
  if (!args.step.empty()) {
    auto index = step_index(*r.plan, args.step);
    if (!index) return index.error();
    r.steps.push_back(*index);
  } else {
    for (size_t i = 0; i < r.plan->steps.size(); ++i) r.steps.push_back(i);
  }
  if (traits.one_recording || !args.step.empty()) return r;
  GYROCAL_TRY(s.preflight(*r.plan));
  return r;
}

Status open_record_file(RecordFile& file, const std::string& output, const Channels& channels) {
  if (const auto parent = std::filesystem::path(output).parent_path(); !parent.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(parent, ec);
    if (ec) return io_error(fmt::format("cannot create {}: {}", parent.string(), ec.message()));
  }
  return file.open(output, channels);
}

struct Recorded {
  int64_t samples = 0;
  double first_t = 0, last_t = 0;
  double offset_s = 0;              // added to a step's times that would go back (a replay's files)
  bool done = false;                // --duration reached
  std::optional<Error> stopped_by;  // the source's error that ended it early
  double elapsed_s() const { return samples > 0 ? last_t - first_t : 0; }
};

// Samples from the source into the file until what is being read ends (a step, the handling
// before it, a log), --duration is reached, a signal arrives or the source fails, with a
// progress line on a terminal.
Status record_samples(Source& s, RecordFile& file, double duration_s, const std::string& what,
                      Recorded& r) {
  const bool tty = ::isatty(STDERR_FILENO);
  std::vector<Sample> buffer(4096);
  bool first_of_part = true;
  auto last_progress = std::chrono::steady_clock::now();
  while (!r.done && !interrupting_signal()) {
    auto got = s.read(buffer, std::chrono::milliseconds(100));
    if (!got) {
      r.stopped_by = got.error();
      break;
    }
    if (got->step_ended) break;
    for (size_t i = 0; i < got->samples; ++i) {
      Sample sample = buffer[i];
      // One recording's time goes on: a part whose clock starts again follows the last.
      if (first_of_part && r.samples > 0 && sample.t_s + r.offset_s <= r.last_t)
        r.offset_s = r.last_t + 1.0 - sample.t_s;
      first_of_part = false;
      sample.t_s += r.offset_s;
      if (r.samples == 0) r.first_t = sample.t_s;
      if (duration_s > 0 && sample.t_s - r.first_t >= duration_s) {
        r.done = true;
        break;
      }
      GYROCAL_TRY(file.write(sample));
      r.last_t = sample.t_s;
      ++r.samples;
    }
    if (tty && std::chrono::steady_clock::now() - last_progress > std::chrono::milliseconds(250)) {
      last_progress = std::chrono::steady_clock::now();
      std::cerr << fmt::format("\rrecording {}{:.1f}{} s, {} samples\033[K", what, r.elapsed_s(),
                               duration_s > 0 ? fmt::format(" / {:.1f}", duration_s) : "",
                               r.samples)
                << std::flush;
    }
  }
  if (tty) std::cerr << "\r\033[K";
  return ok_status();
}

// Every part `what` plans, in order, into the file.
Status record_all(Source& s, RecordFile& file, const RecordArgs& args, const RecordPlan& what,
                  Recorded& r) {
  if (what.steps.empty()) return record_samples(s, file, args.duration_s, "", r);
  const Plan& plan = *what.plan;
  for (size_t k = 0; k < what.steps.size() && !r.done && !r.stopped_by; ++k) {
    if (interrupting_signal()) break;
    const Step& step = plan.steps.at(what.steps[k]);
    const std::string label =
        what.steps.size() > 1 ? fmt::format("{} ({}/{}) ", step.id, k + 1, what.steps.size()) : "";
    if (k > 0 && s.begin_handling(plan, step))
      GYROCAL_TRY(record_samples(s, file, args.duration_s, label, r));
    if (r.done || r.stopped_by || interrupting_signal()) break;
    GYROCAL_TRY(s.begin_step(plan, step));
    GYROCAL_TRY(record_samples(s, file, args.duration_s, label, r));
  }
  return ok_status();
}

}  // namespace

int command_record(const RecordArgs& args) {
  if (args.output.empty()) return fail(bad_input("record needs -o FILE"));
  auto file = record_file_for(args);
  if (!file) return fail(file.error());
  auto source = open_source(args.source);
  if (!source) return fail(source.error());
  Source& s = **source;
  auto what = plan_record(s, args);
  if (!what) return fail(what.error());
  // The channels are the source's once its first part is prepared.
  if (what->steps.size() == 1 || (!what->steps.empty() && !s.traits().one_recording)) {
    Status began = s.begin_step(*what->plan, what->plan->steps.at(what->steps.front()));
    if (!began) return fail(began.error());
  }
  Status opened = open_record_file(**file, args.output, s.channels());
  if (!opened) return fail(opened.error());
  catch_interrupts();
  Recorded recorded;
  Status written = record_all(s, **file, args, *what, recorded);
  if (!written) {
    (*file)->abandon();
    return fail(written.error());
  }
  // What was recorded is kept whatever stopped it: an unplugged device or Ctrl-C loses nothing.
  const std::optional<Error>& stopped_by = recorded.stopped_by;
  if (recorded.samples == 0) {
    (*file)->abandon();
    return fail(stopped_by ? *stopped_by
                           : Error{ErrorCode::kDevice, s.spec() + " delivered no sample"});
  }
  Status committed = (*file)->commit();
  if (!committed) return fail(committed.error());
  s.close();
  std::cerr << fmt::format("wrote {}: {} samples over {:.2f} s from {}\n", args.output,
                           recorded.samples, recorded.elapsed_s(), s.spec());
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
  auto* cmd = app.add_subcommand(
      "record", "write what a source delivers as a replay CSV or a ROS 2 MCAP (docs/devices.md)");
  cmd->add_option("--source", record->source, "source spec: " + source_usage())
      ->capture_default_str();
  cmd->add_option("--duration", record->duration_s,
                  "seconds to record (a live device needs it; sim and replay: the step's)");
  cmd->add_option("-o,--output", record->output, "the file to write")->required();
  cmd->add_option("--format", record->format,
                  "csv (gyrocal's replay CSV) or mcap (ROS 2); default: mcap for FILE.mcap");
  cmd->add_option("--plan", record->plan, "sim and replay: the plan whose steps to record")
      ->capture_default_str();
  cmd->add_option("--step", record->step,
                  "sim, replay and log: one step (default: every step as one recording, or a "
                  "log as it is)");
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
