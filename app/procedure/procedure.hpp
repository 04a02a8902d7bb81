// The calibration procedure: one object that both the non-interactive `run` and the wizard
// drive, so that they can never disagree. It owns the session (created or resumed), the source
// and the plan; it captures steps one at a time and fits what has been captured.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "app/procedure/step_capture.hpp"
#include "core/checks/step_monitor.hpp"
#include "core/fit/fit.hpp"
#include "io/session/session_store.hpp"
#include "io/sources/source.hpp"

namespace gyrocal {

struct ProcedureOptions {
  std::string session_dir = "gyrocal-session";
  std::optional<std::string> plan;     // path or "default"; a new session defaults to "default"
  std::optional<std::string> source;   // spec; a new session defaults to "sim"
  std::optional<double> operator_rpm;  // a tachometer reading for every step
  // A recorded source's steps all measured at open(), before the session is touched (`run`);
  // false reads each step when it is captured (the wizard, `capture`), so that opening a long
  // replay does not stall behind a blank screen for steps the operator may never reach.
  bool measure_recordings_first = true;
  // The plan will be completed (run --complete, capture --complete): a recorded source, which
  // has no samples for added steps, is refused before the session is created.
  bool complete = false;
};

using ProgressFn = std::function<void(const StepProgress&)>;  // StepProgress: step_capture.hpp

class Procedure {
 public:
  // Creates the session or resumes it. A resumed session keeps its plan and source; asking
  // for different ones is an error (the steps already captured would not match). A recorded
  // source (a replay) has every step a run will capture measured here (on resume: those not
  // done, and hard-linked ones whose log changed), before anything is written, with `progress`
  // reporting on it; capture() then only stores the step (a step asked for with redo() is
  // read when captured).
  static Result<Procedure> open(const ProcedureOptions& options, const ProgressFn& progress = {});

  const Plan& plan() const { return session_.data().plan; }
  const SessionStore& session() const { return session_; }
  bool resumed() const { return resumed_; }
  // Every step not done (pending, or failed its checks) or asked to be redone, in plan order:
  // what a run captures.
  std::vector<size_t> steps_to_capture() const;
  size_t steps_done() const;
  // Asks for a step to be captured again. Its old capture stays in the session, and counts,
  // until a new one is committed: an interrupted or aborted redo loses nothing.
  Status redo(const std::string& step_id);

  // The step-capture object of step `index` (the wizard polls it); commit() stores it when it
  // has finished, replacing any earlier capture of the step. Aborting it leaves the session as
  // it was.
  Result<StepCapture> begin_capture(size_t index);
  // `keep_failed`: the operator keeps a step that failed its checks; it is stored as done,
  // with its problems recorded in its notes, and fitted.
  Result<StepRecord> commit(size_t index, StepCapture& capture, bool keep_failed = false);
  // A tachometer reading for the steps captured from now on (stored in the session).
  Status set_operator_rpm(double rpm);
  std::optional<double> operator_rpm() const { return operator_rpm_; }
  const Source& source() const { return *source_; }
  // A live source streams between steps too: the wizard and `run --auto` read it to see the
  // cube placed (placement_monitor.hpp). Not while a capture is under way.
  Source& source() { return *source_; }
  // Opens the session's source again: a device unplugged and plugged back in.
  Status reopen_source();
  // begin_capture, polled to the end with `progress`, then commit: what `run` does per step.
  Result<StepRecord> capture(size_t index, const ProgressFn& progress = {});
  // Fits the done steps and stores the fit in the session.
  Result<FitReport> fit(FitMethod method = FitMethod::kLinear, FitLoss loss = FitLoss::kL2);
  // Completes this session's plan at the bench: the plan advisor's completion (docs/plan.md),
  // predicted with what the session measured, appended to the plan, stored in the session
  // with a record of what was added and why (a resume keeps them), and their steps captured
  // next. No extension (an empty step list) when the plan already reaches every tolerance it
  // can. A recorded source has no samples for steps it was not recorded with: refused.
  Result<PlanExtension> complete_plan();
  // Another plan for a session that has nothing captured yet (the wizard's start screen offers
  // the built-in ones); refused once a step is done, whose capture would not match.
  Status replace_plan(const Plan& plan);
  // What resuming found and did that the operator should know: a step whose raw file (a hard
  // link to a replayed log) has changed since it was captured is pending again.
  const std::vector<std::string>& notes() const { return notes_; }

 private:
  // A step measured but not yet stored, and the recorded file that holds its samples (none
  // for a part of one recording or a step's log: the session writes the step's samples).
  struct Measured {
    StepRecord record;
    std::optional<RecordedFile> file;
  };
  // The `wanted` steps of a recorded source read through the live checks, by step index.
  static Result<std::vector<std::optional<Measured>>> measure_recorded(
      const Plan& plan, Source& source, std::optional<double> rpm, const ProgressFn& progress,
      const std::vector<bool>& wanted);
  Result<StepRecord> store(size_t index, StepRecord record);
  // Brings a recorded source's file into the session as step `index`'s raw file (a hard link
  // where it can), once it is known to still be what was measured; notes how in `record`.
  // A recorded step's samples into the session: its file kept where the source has one, else
  // written anew (write_recorded_step).
  Status keep_or_write_recorded(size_t index, const std::optional<RecordedFile>& file,
                                StepRecord& record);
  // A recorded step without a file the session keeps: its samples read again from the source
  // and written as the step's raw file.
  Status write_recorded_step(size_t index, StepRecord& record);
  Status keep_recorded(size_t index, const RecordedFile& file, StepRecord& record);
  // Where step `index`'s raw samples live in the session.
  std::string raw_path_of(size_t index) const;

  Procedure(SessionStore session, std::unique_ptr<Source> source, bool resumed,
            std::optional<double> rpm, std::vector<std::optional<Measured>> measured,
            std::vector<std::string> notes)
      : session_(std::move(session)),
        source_(std::move(source)),
        resumed_(resumed),
        operator_rpm_(rpm),
        measured_(std::move(measured)),
        notes_(std::move(notes)) {}

  SessionStore session_;
  std::unique_ptr<Source> source_;
  bool resumed_ = false;
  std::optional<double> operator_rpm_;
  std::vector<std::optional<Measured>> measured_;  // by step index; empty unless recorded
  std::set<size_t> redo_;                          // steps to capture again although done
  std::vector<std::string> notes_;
};

// Fits a session's done steps and stores the fit in it (what `gyrocal fit` does).
Result<FitReport> fit_session(SessionStore& session, FitMethod method, FitLoss loss);

// Current UTC time, ISO 8601: the app's clock (core has none).
std::string utc_now_iso8601();

}  // namespace gyrocal
