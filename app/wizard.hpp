// The operator's wizard: the procedure driven one placement at a time through the screens of
// wizard_view.hpp. The controller collects a view, the terminal draws its lines and returns
// keys; the terminal is an interface so that tests can drive the controller without ncurses.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "app/procedure.hpp"

namespace gyrocal {

class Terminal {
 public:
  static constexpr int kNoKey = -1;
  static constexpr int kEnter = '\n';
  static constexpr int kBackspace = 127;
  static constexpr int kUp = 0x1001, kDown = 0x1002, kPageUp = 0x1003, kPageDown = 0x1004;
  virtual ~Terminal() = default;
  virtual void draw(const std::vector<std::string>& lines) = 0;
  virtual int width() const = 0;
  virtual int height() const = 0;
  // The next key, waiting at most `timeout_ms` (0: do not wait); kNoKey when none came.
  virtual int read_key(int timeout_ms) = 0;
};

// The terminal on stdin/stdout through ncursesw; restores the terminal when destroyed.
Result<std::unique_ptr<Terminal>> open_ncurses_terminal();

struct WizardOptions {
  ProcedureOptions procedure;
  // Start each step without waiting for Enter (the simulator and a replay place the cube
  // themselves: the step begins as soon as the previous one is stored).
  bool auto_start = false;
};

// Runs the wizard until the operator quits; the exit code as `run`'s: 0 with a trustworthy
// fit, 3 when the fit is not; 0 when quitting before the fit (the session is saved and
// resumes where it stopped). An error when the session or source cannot be opened.
Result<int> run_wizard(const WizardOptions& options, Terminal& terminal);

}  // namespace gyrocal
