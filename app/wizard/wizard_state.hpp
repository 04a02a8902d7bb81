// What the wizard's screens share: the procedure, the step in hand, the capture that the
// capture screen runs and the failed-check screen ends, the live device between steps, and the
// line that says what just happened. The screens (screen.hpp) move between each other by
// ScreenId; the actions more than one screen takes are here, once.
#pragma once

#include <optional>
#include <set>
#include <string>

#include "app/procedure/history_record.hpp"
#include "app/procedure/procedure.hpp"
#include "app/procedure/step_capture.hpp"
#include "app/wizard/device_watch.hpp"
#include "app/wizard/wizard_view.hpp"

namespace gyrocal {

// The wizard's screens; kQuit ends it (the session is saved as it stands).
enum class ScreenId { kStart, kPlace, kCapture, kFailed, kResults, kQuit };

// What completing the plan did.
enum class Completion { kFailed, kNothingAdded, kAdded };

struct WizardState {
  WizardState(Procedure& p, bool auto_start_steps) : procedure(p), auto_start(auto_start_steps) {}

  Procedure& procedure;
  // Start each step as soon as it can start: cleared whenever the operator must decide.
  bool auto_start = false;
  size_t index = 0;                    // the step in hand
  std::string message;                 // what just happened, for the next screen drawn
  std::set<size_t> skipped;            // steps skipped for now: they stay to be captured
  std::optional<StepCapture> capture;  // the step being captured, or ended with a failed check
  StepProgress progress;               // the capture's, as last drawn
  DeviceWatch device;                  // a live device between steps
  HistoryOptions history;              // where trustworthy fits and exports are recorded
  std::string history_recorded_at;     // the session's updated_at when its fit was recorded

  const Plan& plan() const { return procedure.plan(); }
  // The step in hand as the step screens show it: its place in the plan, the capture's
  // progress, the message; each screen adds what is its own.
  StepView step_view() const;
  bool live() const { return procedure.source().traits().live; }

  // The next step to capture after the skipped ones (kPlace), or the results when none is left.
  ScreenId next_step();
  // Between steps, a live device is read into the watch of the step in hand.
  void watch_placement();
  // How long a screen between steps waits for a key: a device streams while the cube is
  // placed, and is read often enough to keep up.
  int between_steps_wait_ms() const { return live() && !device.lost() ? 50 : 250; }
  // The device failed: the screen says so, and Enter reconnects.
  void lose_source(const Error& e);
  // Discards the capture in progress, if there is one.
  void abort_capture();
  // Stores the capture as the step's (`keep_failed`: with its failed check in its notes), then
  // the next step; the step again when it could not be stored.
  ScreenId commit(bool keep_failed);
  // Adds the plan advisor's steps to the session's plan, and says so in the message.
  Completion complete_plan();
};

}  // namespace gyrocal
