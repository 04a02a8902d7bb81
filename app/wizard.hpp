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
  // SIGINT, SIGTERM or SIGHUP arrived: the wizard quits, saving what is done.
  static constexpr int kInterrupt = 0x1100;
  virtual ~Terminal() = default;
  virtual void draw(const std::vector<std::string>& lines) = 0;
  virtual int width() const = 0;
  virtual int height() const = 0;
  // Whether the terminal shows UTF-8; otherwise the lines are drawn in ASCII.
  virtual bool utf8() const { return true; }
  // The next key, waiting at most `timeout_ms` (0: do not wait); kNoKey when none came.
  virtual int read_key(int timeout_ms) = 0;
};

// The terminal on stdin/stdout through ncursesw: colour where it has it, ASCII where the
// locale is not UTF-8, and restored when destroyed. SIGINT, SIGTERM and SIGHUP become
// kInterrupt keys, so that every exit goes through the destructor.
Result<std::unique_ptr<Terminal>> open_ncurses_terminal();
// The signal that interrupted the wizard, 0 if none: the exit code is then 128 + it.
int interrupting_signal();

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
