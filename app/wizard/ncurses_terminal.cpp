#include <curses.h>
#include <langinfo.h>
#include <unistd.h>

#include <clocale>
#include <string_view>

#include "app/exit/interrupt.hpp"
#include "app/wizard/terminal.hpp"

namespace gyrocal {

namespace {

class NcursesTerminal : public Terminal {
 public:
  NcursesTerminal(SCREEN* screen, bool utf8) : screen_(screen), utf8_(utf8) {
    cbreak();
    noecho();
    keypad(stdscr, TRUE);
    curs_set(0);
    if (has_colors()) {
      start_color();
      use_default_colors();
      init_pair(kPass, COLOR_GREEN, -1);
      init_pair(kWarn, COLOR_YELLOW, -1);
      init_pair(kFail, COLOR_RED, -1);
      colour_ = true;
    }
  }
  ~NcursesTerminal() override {
    endwin();
    delscreen(screen_);
  }
  void draw(const Drawing& screen) override {
    erase();
    for (size_t i = 0; i < screen.lines.size() && static_cast<int>(i) < LINES; ++i)
      mvaddstr(static_cast<int>(i), 0, screen.lines[i].c_str());
    if (colour_)
      for (const ToneMark& m : screen.marks)
        if (static_cast<int>(m.row) < LINES)
          mvchgat(static_cast<int>(m.row), static_cast<int>(m.column), static_cast<int>(m.length),
                  A_BOLD, pair_of(m.tone), nullptr);
    refresh();
  }
  int width() const override { return COLS; }
  int height() const override { return LINES; }
  bool utf8() const override { return utf8_; }
  int read_key(int timeout_ms) override {
    if (interrupting_signal()) return kInterrupt;
    timeout(timeout_ms);
    const int c = getch();
    if (interrupting_signal()) return kInterrupt;
    if (c == ERR || c == KEY_RESIZE) return kNoKey;  // a resize redraws at the next turn
    if (c == KEY_ENTER || c == '\r' || c == '\n') return kEnter;
    if (c == KEY_BACKSPACE || c == 8) return kBackspace;
    if (c == KEY_UP) return kUp;
    if (c == KEY_DOWN) return kDown;
    if (c == KEY_PPAGE) return kPageUp;
    if (c == KEY_NPAGE) return kPageDown;
    return c;
  }

 private:
  enum Pair : short { kPass = 1, kWarn = 2, kFail = 3 };
  static short pair_of(Tone tone) {
    switch (tone) {
      case Tone::kPass:
        return kPass;
      case Tone::kWarn:
        return kWarn;
      case Tone::kFail:
        break;
    }
    return kFail;
  }

  SCREEN* screen_;
  bool utf8_;
  bool colour_ = false;
};

}  // namespace

Result<std::unique_ptr<Terminal>> open_ncurses_terminal() {
  if (!::isatty(STDIN_FILENO) || !::isatty(STDOUT_FILENO))
    return bad_input("the wizard needs a terminal; scripts use `gyrocal run` (docs/cli.md)");
  std::setlocale(LC_ALL, "");
  const bool utf8 = std::string_view(nl_langinfo(CODESET)) == "UTF-8";
  SCREEN* screen = newterm(nullptr, stdout, stdin);
  if (!screen) return bad_input("cannot open the terminal (is TERM set?)");
  catch_interrupts();
  return std::unique_ptr<Terminal>(new NcursesTerminal(screen, utf8));
}

}  // namespace gyrocal
