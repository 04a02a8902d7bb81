// What the wizard needs of a terminal: draw lines, say its size, return keys. An interface, so
// that tests drive the wizard without one; ncurses_terminal.cpp is the real one.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "app/wizard/wizard_view.hpp"
#include "core/base/result.hpp"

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
  // The screen's lines from the top, its marked statuses in their tones where there is colour.
  virtual void draw(const Drawing& screen) = 0;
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

}  // namespace gyrocal
