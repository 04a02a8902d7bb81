// The operator's wizard: the procedure driven one placement at a time through the screens of
// wizard_view.hpp. The controller collects a view, the terminal (terminal.hpp) draws its lines
// and returns keys.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "app/procedure/history_record.hpp"
#include "app/procedure/procedure.hpp"
#include "app/wizard/terminal.hpp"

namespace gyrocal {

struct WizardOptions {
  ProcedureOptions procedure;
  // Start each step without waiting for Enter (the simulator and a replay place the cube
  // themselves: the step begins as soon as the previous one is stored).
  bool auto_start = false;
  // The simulated bench twenty times faster than real time (demos, tests): a sim source gets
  // realtime=1,speed=20 unless its spec says otherwise. Other sources are not affected.
  bool fast = false;
  // Where a trustworthy fit and each export are recorded (docs/history.md).
  HistoryOptions history;
};

// Runs the wizard until the operator quits; the exit code as `run`'s: 0 with a trustworthy
// fit, 3 when the fit is not; 0 when quitting before the fit (the session is saved and
// resumes where it stopped). An error when the session or source cannot be opened.
Result<int> run_wizard(const WizardOptions& options, Terminal& terminal);

}  // namespace gyrocal
