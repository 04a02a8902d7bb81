#include "app/wizard/wizard.hpp"

#include <algorithm>
#include <chrono>

#include "app/exit/exit_code.hpp"
#include "app/wizard/capture_screen.hpp"
#include "app/wizard/failed_screen.hpp"
#include "app/wizard/place_screen.hpp"
#include "app/wizard/results_screen.hpp"
#include "app/wizard/scrolling.hpp"
#include "app/wizard/start_screen.hpp"
#include "io/sources/source_spec.hpp"

namespace gyrocal {

namespace {

// The state machine between the screens: it ticks the screen in hand, draws its view (the
// help over it when asked), and gives it the keys that help and scrolling do not take.
class Wizard {
 public:
  Wizard(Procedure& procedure, Terminal& terminal, bool auto_start, HistoryOptions history)
      : state_(procedure, auto_start), terminal_(terminal), start_(procedure) {
    state_.history = std::move(history);
  }

  int run() {
    using Clock = std::chrono::steady_clock;
    auto next_draw = Clock::now();
    while (current_ != ScreenId::kQuit) {
      if (const std::optional<ScreenId> to = screen().tick(state_, help_)) go(*to);
      // A screen that waits for keys is drawn before each wait; a capture at 4 Hz, and at once
      // on arriving.
      const int wait = screen().key_wait_ms(state_);
      if (wait > 0 || arrived_ || Clock::now() >= next_draw) {
        draw();
        arrived_ = false;
        next_draw = Clock::now() + std::chrono::milliseconds(250);
      }
      handle(terminal_.read_key(wait));
    }
    state_.abort_capture();
    return results_.exit_code().value_or(kExitOk);
  }

 private:
  Screen& screen() {
    switch (current_) {
      case ScreenId::kPlace:
        return place_;
      case ScreenId::kCapture:
        return capture_;
      case ScreenId::kFailed:
        return failed_;
      case ScreenId::kResults:
        return results_;
      case ScreenId::kStart:
      case ScreenId::kQuit:
        break;
    }
    return start_;
  }

  void go(ScreenId to) {
    current_ = to;
    scroll_ = 0;
    arrived_ = true;
    if (to != ScreenId::kQuit) screen().enter(state_);
  }

  void draw() {
    const WizardView view = help_ ? WizardView{HelpView{}} : screen().view(state_);
    const Drawing drawing = render_screen(view, terminal_.width(), terminal_.utf8());
    terminal_.draw(
        scrolled(drawing, scroll_, terminal_.width(), terminal_.height(), terminal_.utf8()));
  }

  void handle(int key) {
    if (key == Terminal::kNoKey) return;
    if (key == Terminal::kInterrupt) {
      state_.abort_capture();
      current_ = ScreenId::kQuit;
      return;
    }
    if (help_) {  // any key closes the help
      help_ = false;
      return;
    }
    if (!screen().takes_every_key()) {
      if (key == '?') {
        help_ = true;
        return;
      }
      const int page = std::max(1, terminal_.height() - 2);
      if (key == Terminal::kUp || key == Terminal::kDown || key == Terminal::kPageUp ||
          key == Terminal::kPageDown) {
        scroll_ += key == Terminal::kUp       ? -1
                   : key == Terminal::kDown   ? 1
                   : key == Terminal::kPageUp ? -page
                                              : page;
        scroll_ = std::max(0, scroll_);
        return;
      }
    }
    if (const std::optional<ScreenId> to = screen().key(state_, key)) go(*to);
  }

  WizardState state_;
  Terminal& terminal_;
  StartScreen start_;
  PlaceScreen place_;
  CaptureScreen capture_;
  FailedScreen failed_;
  ResultsScreen results_;
  ScreenId current_ = ScreenId::kStart;
  bool help_ = false;  // the help is drawn over the screen in hand, which goes on capturing
  int scroll_ = 0;
  bool arrived_ = true;  // on a screen not drawn yet
};

}  // namespace

Result<int> run_wizard(const WizardOptions& options, Terminal& terminal) {
  ProcedureOptions procedure_options = options.procedure;
  // With no source, a new session opens on the simulated bench paced in real time.
  if (!procedure_options.source && !SessionStore::exists(procedure_options.session_dir))
    procedure_options.source = "sim,realtime=1";
  if (options.fast) {
    if (!procedure_options.source) {
      // Resuming: the session's own source, paced faster (pacing is not part of its identity).
      auto session = SessionStore::open(procedure_options.session_dir);
      if (!session) return session.error();
      procedure_options.source = session->data().source_spec;
    }
    auto spec = parse_source_spec(*procedure_options.source);
    if (!spec) return spec.error();
    if (spec->kind == "sim") {
      spec->options.try_emplace("realtime", "1");
      spec->options.try_emplace("speed", "20");
      procedure_options.source = spec->to_string();
    }
  }
  // The wizard captures a step when the operator starts it, the first screen at once.
  procedure_options.measure_recordings_first = false;
  auto procedure = Procedure::open(procedure_options);
  if (!procedure) return procedure.error();
  Wizard wizard(*procedure, terminal, options.auto_start, options.history);
  return wizard.run();
}

}  // namespace gyrocal
