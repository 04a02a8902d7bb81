#include "app/wizard/wizard.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <set>
#include <sstream>

#include "app/exit/exit_code.hpp"
#include "app/procedure/export.hpp"
#include "app/procedure/noise_analysis.hpp"
#include "app/procedure/placement_monitor.hpp"
#include "app/procedure/plan_advice.hpp"
#include "app/procedure/text_report.hpp"
#include "app/wizard/wizard_view.hpp"
#include "core/base/text.hpp"
#include "io/files/atomic_file.hpp"
#include "io/sources/source_spec.hpp"

namespace gyrocal {

namespace {

constexpr int kEscape = 27;

std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

enum class Screen { kStart, kPlace, kCapture, kFailed, kResults };

// What the start screen says: what resuming found (a changed step to capture again), the
// plan's predicted standard errors, then what it cannot reach and the step that would.
struct StartAdvice {
  std::vector<std::string> lines;
  bool completes = false;  // the advisor has steps that complete the plan
};

StartAdvice plan_advice(const Procedure& procedure) {
  const AdvisorInputs in =
      advisor_inputs_from(procedure.session().data(), procedure.source().channels().mag);
  PredictedAdvice advice = predicted_advice(procedure.plan(), in);
  StartAdvice out{procedure.notes(), advice.completes};
  out.lines.push_back(std::move(advice.summary));
  out.lines.insert(out.lines.end(), advice.warnings.begin(), advice.warnings.end());
  return out;
}

class Wizard {
 public:
  Wizard(Procedure& procedure, Terminal& terminal, bool auto_start)
      : procedure_(procedure),
        terminal_(terminal),
        auto_start_(auto_start),
        advice_(plan_advice(procedure)) {}

  int run() {
    using Clock = std::chrono::steady_clock;
    auto next_draw = Clock::now();
    while (!quit_) {
      const bool live = procedure_.source().traits().live;
      if (live && (screen_ == Screen::kStart || screen_ == Screen::kPlace)) watch_placement();
      // The simulator and a replay place the cube themselves; a device starts when it is placed.
      if (screen_ == Screen::kPlace && auto_start_ && !help_ &&
          (!live || (placement_ && placement_->ready)))
        start_step();
      if (screen_ == Screen::kCapture) {
        // Capture a little, draw at 4 Hz, and keep reading keys in between.
        poll_capture();
        if (Clock::now() >= next_draw || screen_ != Screen::kCapture) {
          if (screen_ == Screen::kCapture) progress_ = capture_->progress(true);
          draw();
          next_draw = Clock::now() + std::chrono::milliseconds(250);
        }
        handle(terminal_.read_key(0));
      } else {
        draw();
        // A device streams while the cube is placed: read it often enough to keep up.
        handle(terminal_.read_key(live && !source_lost_ ? 50 : 250));
      }
    }
    if (capture_) capture_->abort();
    if (report_) return exit_code_for(report_->verdict);
    if (fit_error_) return exit_code_for(*fit_error_);  // the results said why nothing was fitted
    return kExitOk;
  }

 private:
  const Plan& plan() const { return procedure_.plan(); }

  void draw() {
    WizardView view;
    if (help_) {
      view = HelpView{};
    } else if (screen_ == Screen::kStart) {
      const SessionData& d = procedure_.session().data();
      view = StartView{.source_spec = d.source_spec,
                       .rate_hz = procedure_.source().nominal_rate_hz(),
                       .rate_seen_hz = placement_ ? placement_->rate_hz : 0.0,
                       .channels = procedure_.source().channels(),
                       .plan_name = plan().name,
                       .steps = plan().steps.size(),
                       .done = procedure_.steps_done(),
                       .session_dir = procedure_.session().dir(),
                       .resumed = procedure_.resumed(),
                       .rpm = plan().turntable.rpm,
                       .direction = to_string(plan().turntable.direction),
                       .operator_rpm = procedure_.operator_rpm(),
                       .typing = typing_,
                       .advice = advice_.lines,
                       .can_complete = can_complete_before(),
                       .other_plan = other_plan()};
    } else if (screen_ == Screen::kResults) {
      view = ResultsView{.report = report_ ? &*report_ : nullptr,
                         .report_lines = report_lines_,
                         .noise_lines = noise_lines_,
                         .exported = exported_,
                         .sensor_lines = sensor_lines_,
                         .message = message_,
                         .can_complete = can_complete_after()};
    } else {
      StepView v;
      v.plan = &plan();
      v.index = index_;
      v.capturing = screen_ == Screen::kCapture || screen_ == Screen::kFailed;
      v.progress = progress_;
      if (screen_ == Screen::kFailed) v.problems = problems_;
      v.confirm_keep = confirm_keep_;
      v.note = message_;
      if (screen_ == Screen::kPlace) v.placement = placement_;
      v.auto_start = auto_start_;
      view = v;
    }
    terminal_.draw(scrolled(render_screen(view, terminal_.width(), terminal_.utf8())));
  }

  // A screen taller than the terminal: its status area and key line (the fixed rows) stay at
  // the bottom, the rest scrolls above them, with a hint where there is room for one.
  Drawing scrolled(Drawing screen) {
    const std::vector<std::string>& lines = screen.lines;
    const auto fixed = static_cast<int>(std::min(screen.fixed_rows, lines.size()));
    const int visible = std::max(1, terminal_.height() - fixed);
    const int body = static_cast<int>(lines.size()) - fixed;
    if (body <= visible) {
      scroll_ = 0;
      return screen;
    }
    scroll_ = std::clamp(scroll_, 0, body - visible);
    Drawing window;
    window.fixed_rows = screen.fixed_rows;
    window.lines.assign(lines.begin() + scroll_, lines.begin() + scroll_ + visible);
    window.lines.insert(window.lines.end(), lines.end() - fixed, lines.end());
    // The longest hint that fits on a fixed row, the key line first.
    const bool utf8 = terminal_.utf8();
    const std::vector<std::string> hints = {utf8 ? "    ↑↓ PgUp PgDn: more" : "    PgUp PgDn: more",
                                            utf8 ? "  ↓ more" : "  PgDn: more"};
    bool hinted = false;
    for (const std::string& hint : hints)
      for (auto row = window.lines.rbegin(); !hinted && row != window.lines.rbegin() + fixed; ++row)
        if (display_columns(*row) + display_columns(hint) <=
            static_cast<size_t>(terminal_.width())) {
          *row += hint;
          hinted = true;
        }
    for (ToneMark m : screen.marks) {
      const auto row = static_cast<int>(m.row);
      if (row >= body) {
        m.row = static_cast<size_t>(visible + row - body);
      } else if (row >= scroll_ && row < scroll_ + visible) {
        m.row = static_cast<size_t>(row - scroll_);
      } else {
        continue;
      }
      window.marks.push_back(m);
    }
    return window;
  }

  // The next step to capture after the skipped ones, or the results when none is left.
  void next_step() {
    for (size_t i : procedure_.steps_to_capture())
      if (!skipped_.count(i)) {
        index_ = i;
        screen_ = Screen::kPlace;
        return;
      }
    show_results();
  }

  void show_results() {
    screen_ = Screen::kResults;
    exported_.clear();
    auto report = procedure_.fit();
    fit_error_.reset();
    if (!report) {
      fit_error_ = report.error();
      report_.reset();
      report_lines_.clear();
      message_ = "nothing to fit yet: " + report.error().message;
      return;
    }
    report_ = std::move(*report);
    report_lines_ = split_lines(format_fit_report(*report_, procedure_.session().data()));
    sensor_lines_ = sensor_lines(procedure_.session().data());
    results_complete_ = false;
    if (!report_->verdict.precise && !procedure_.source().traits().recorded) {
      const AdvisorInputs in =
          advisor_inputs_from(procedure_.session().data(), procedure_.source().channels().mag);
      const auto done = completion_of(plan(), in.prediction);
      results_complete_ = done && !done->added.empty();
    }
    message_.clear();
    analyse_static_steps();
  }

  // The static steps long enough for an Allan curve: the first one's deviation at octave taus
  // and noise terms for the results screen, all of them for the export.
  void analyse_static_steps() {
    noise_lines_.clear();
    auto noise = gyrocal::analyse_static_steps(procedure_.session());
    static_noise_error_.reset();
    static_noise_.clear();
    if (!noise) {
      static_noise_error_ = noise.error();
      noise_lines_.push_back("static steps: " + noise.error().message);
      return;
    }
    static_noise_ = std::move(*noise);
    if (static_noise_.empty()) return;
    const StaticStepNoise& first = static_noise_.front();
    noise_lines_.push_back("");
    noise_lines_.push_back("static step " + first.step_id +
                           ": overlapping Allan deviation, °/s (x y z)");
    const auto& axes = first.report.axes;
    for (const std::string& line :
         allan_chart({axes[0].curve, axes[1].curve, axes[2].curve}, 60, 12))
      noise_lines_.push_back("  " + line);
    for (size_t k = 0; k < axes[0].curve.size(); ++k)
      noise_lines_.push_back(fmt::format("  τ {:>9.4g} s  {:.3e}  {:.3e}  {:.3e}",
                                         axes[0].curve[k].tau_s, axes[0].curve[k].adev,
                                         axes[1].curve[k].adev, axes[2].curve[k].adev));
    for (const std::string& line : noise_summary_lines(first.report))
      noise_lines_.push_back("  " + line);
    if (first.accel)
      for (const std::string& line : noise_summary_lines(*first.accel))
        noise_lines_.push_back("  " + line);
  }

  // Between steps a live device streams: read it into the watch for the step to place (the
  // first one to capture on the start screen), for the screen and --auto.
  void watch_placement() {
    if (source_lost_) return;
    if (!monitor_ || monitor_index_ != index_) {
      monitor_.emplace(procedure_.source(), plan(), plan().steps.at(index_));
      monitor_index_ = index_;
    }
    Status polled = monitor_->poll(std::chrono::milliseconds(0));
    if (!polled) {
      lose_source(polled.error());
      return;
    }
    placement_ = monitor_->view();
  }

  // A device that failed (unplugged, stalled): the screen says so, and Enter reconnects.
  void lose_source(const Error& e) {
    source_lost_ = true;
    monitor_.reset();
    placement_.reset();
    auto_start_ = false;
    message_ = "the device stopped; press Enter to reconnect\n" + e.message;
  }

  void start_step() {
    const Step& step = plan().steps.at(index_);
    monitor_.reset();  // the capture reads the source now
    placement_.reset();
    if (source_lost_) {
      Status reopened = procedure_.reopen_source();
      if (!reopened) {
        message_ = "reconnecting failed; press Enter to try again\n" + reopened.error().message;
        return;
      }
      source_lost_ = false;
    }
    if (procedure_.session().data().steps.at(index_).status == StepStatus::kDone) {
      Status redo = procedure_.redo(step.id);  // captured again; the old one kept until then
      if (!redo) {
        message_ = redo.error().message;
        return;
      }
    }
    auto capture = procedure_.begin_capture(index_);
    if (!capture) {
      message_ = "cannot start " + step.id + ": " + capture.error().message;
      auto_start_ = false;  // do not retry in a loop: the operator decides
      return;
    }
    capture_.emplace(std::move(*capture));
    progress_ = capture_->progress(false);
    message_.clear();
    screen_ = Screen::kCapture;
  }

  void abort_step() {
    if (capture_) capture_->abort();
    capture_.reset();
    screen_ = Screen::kPlace;
  }

  void poll_capture() {
    auto ended = capture_->poll();
    if (!ended) {
      const std::string what =
          "the capture stopped, nothing of it stored: " + capture_->fail(ended.error()).message;
      capture_.reset();
      screen_ = Screen::kPlace;
      if (procedure_.source().traits().live)
        lose_source(Error{ended.error().code, what});
      else
        message_ = what;
      auto_start_ = false;
      return;
    }
    if (!*ended) return;
    progress_ = capture_->progress(true);
    auto record = capture_->result();
    if (!record) {
      message_ = record.error().message;
      auto_start_ = false;
      abort_step();
      return;
    }
    if (record->status == StepStatus::kFailed) {
      problems_ = record->checks->problems();
      confirm_keep_ = false;
      screen_ = Screen::kFailed;
      return;
    }
    commit(false);
  }

  void commit(bool keep_failed) {
    auto stored = procedure_.commit(index_, *capture_, keep_failed);
    capture_.reset();
    if (!stored) {
      message_ = "could not store the step: " + stored.error().message;
      screen_ = Screen::kPlace;
      auto_start_ = false;
      return;
    }
    skipped_.erase(index_);
    message_ = "step " + stored->id + " stored" + (keep_failed ? ", with its warning" : "");
    next_step();
  }

  void export_files() {
    exported_.clear();
    if (static_noise_error_) {
      message_ = "export failed: " + static_noise_error_->message;
      return;
    }
    for (const auto& [format, name] :
         {std::pair{"json", "gyro_cal.json"}, std::pair{"header", "gyro_cal.h"}}) {
      // The static steps were analysed for the results screen: not again.
      auto text = export_text(procedure_.session(), format, static_noise_);
      if (!text) {
        message_ = "export failed: " + text.error().message;
        return;
      }
      const std::string path = procedure_.session().dir() + "/" + name;
      Status written = write_file_atomic(path, *text);
      if (!written) {
        message_ = "export failed: " + written.error().message;
        return;
      }
      exported_.push_back(path);
    }
    if (!static_noise_.empty()) {
      const std::string path = procedure_.session().dir() + "/imu.yaml";
      const StaticStepNoise& still = static_noise_.front();
      Status written = write_file_atomic(
          path, kalibr_imu_yaml(still.report, still.accel ? &*still.accel : nullptr));
      if (!written) {
        message_ = "export failed: " + written.error().message;
        return;
      }
      exported_.push_back(path);
    }
  }

  void handle(int key) {
    if (key == Terminal::kNoKey) return;
    if (key == Terminal::kInterrupt) {
      abort_step();
      quit_ = true;
      return;
    }
    if (help_) {
      help_ = false;
      return;
    }
    if (typing_active_) {
      type_rpm(key);
      return;
    }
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
    const Screen before = screen_;
    handle_screen_key(key);
    if (screen_ != before) scroll_ = 0;
  }

  void handle_screen_key(int key) {
    switch (screen_) {
      case Screen::kStart:
        if (key == Terminal::kEnter) next_step();
        if (key == 'c' && can_complete_before()) complete_plan();
        if (key == 'p' && !other_plan().empty()) switch_plan();
        if (key == 't') typing_active_ = true;
        if (key == 'q') quit_ = true;
        break;
      case Screen::kPlace:
        if (key == Terminal::kEnter) start_step();
        if (key == 's') {
          skipped_.insert(index_);
          message_ = "skipped " + plan().steps[index_].id + " (it stays to be captured)";
          next_step();
        }
        if (key == 'b' && index_ > 0) {
          --index_;
          message_.clear();
        }
        if (key == 'q') quit_ = true;
        break;
      case Screen::kCapture:
        if (key == 'a') {
          abort_step();
          message_ = "aborted: nothing of that capture was kept";
          auto_start_ = false;
        }
        if (key == 'q') {
          abort_step();
          quit_ = true;
        }
        break;
      case Screen::kFailed:
        if (confirm_keep_) {
          if (key == 'y') commit(true);
          if (key == 'n') confirm_keep_ = false;
        } else {
          if (key == 'r') {
            abort_step();
            message_ = "redo " + plan().steps[index_].id + ": place the cube again";
            auto_start_ = false;
          }
          if (key == 'k') confirm_keep_ = true;
          if (key == 'q') {
            abort_step();
            quit_ = true;
          }
        }
        break;
      case Screen::kResults:
        if (confirm_export_) {  // the fit is not trustworthy: asked once before writing
          confirm_export_ = false;
          message_.clear();
          if (key == 'y') export_files();
          break;
        }
        if (key == 'e') {
          if (report_ && !report_->verdict.accepted) {
            confirm_export_ = true;
            message_ =
                "The fit is NOT trustworthy (see the verdict). Export it anyway, marked "
                "GYROCAL_TRUSTWORTHY 0?  y: export    any other key: no";
          } else {
            export_files();
          }
        }
        if (key == 'r') redo_suspect(0);
        if (key == 'c' && can_complete_after() && complete_plan()) {
          results_complete_ = false;
          next_step();
        }
        if (key >= '1' && key <= '9') redo_suspect(static_cast<size_t>(key - '1'));
        if (key == 'b') {
          index_ = plan().steps.size() - 1;
          screen_ = Screen::kPlace;
          message_.clear();
        }
        if (key == 'q') quit_ = true;
        break;
    }
  }

  // Whether the plan advisor has steps to add: before capturing, when the plan cannot reach a
  // tolerance; after a fit, when a group is beyond its tolerance. Never on a replay (it has
  // no samples for steps it was not recorded with).
  bool can_complete_before() const {
    return !procedure_.source().traits().recorded && advice_.completes;
  }
  bool can_complete_after() const { return results_complete_; }

  // The built-in plan a session with nothing captured may switch to: the seed's nine steps for
  // the default plan and back (docs/plan.md); none for a plan file or once a step is done.
  std::string other_plan() const {
    if (procedure_.steps_done() > 0 || !procedure_.session().data().plan_extensions.empty())
      return {};
    if (plan().name == "default") return "seed";
    if (plan().name == "seed") return "default";
    return {};
  }

  void switch_plan() {
    const std::string name = other_plan();
    Status replaced = procedure_.replace_plan(*builtin_plan(name));
    if (!replaced) {
      message_ = "could not switch the plan: " + replaced.error().message;
      return;
    }
    advice_ = plan_advice(procedure_);
    message_ = "plan '" + name + "' for this session";
    advice_.lines.insert(advice_.lines.begin(), message_);
  }

  // Adds the advisor's steps to this session's plan (stored: a resume keeps them), and says so.
  bool complete_plan() {
    auto extension = procedure_.complete_plan();
    if (!extension) {
      message_ = "could not complete the plan: " + extension.error().message;
      return false;
    }
    advice_ = plan_advice(procedure_);
    advice_.completes = false;  // asked once
    if (extension->step_ids.empty()) {
      message_ = "the plan reaches every tolerance it can: nothing added";
      advice_.lines.insert(advice_.lines.begin(), message_);
      return false;
    }
    message_ = "added to this session's plan: " + joined(extension->step_ids) + " (" +
               extension->why + ")";
    advice_.lines.insert(advice_.lines.begin(), message_);
    return true;
  }

  void redo_suspect(size_t n) {
    if (!report_ || n >= report_->suspect_steps.size()) {
      message_ = report_ && !report_->suspect_steps.empty() ? "no such suspect step"
                                                            : "no suspect step to redo";
      return;
    }
    const std::string& id = report_->suspect_steps[n];
    for (size_t i = 0; i < plan().steps.size(); ++i)
      if (plan().steps[i].id == id) {
        index_ = i;
        screen_ = Screen::kPlace;
        message_ = "redo the suspect step " + id;
        auto_start_ = false;
      }
  }

  void type_rpm(int key) {
    if ((key >= '0' && key <= '9') || key == '.') {
      typing_ += static_cast<char>(key);
      typing_active_ = true;
    } else if (key == Terminal::kBackspace && !typing_.empty()) {
      typing_.pop_back();
    } else if (key == kEscape) {
      typing_.clear();
      typing_active_ = false;
    } else if (key == Terminal::kEnter) {
      char* end = nullptr;
      const double rpm = std::strtod(typing_.c_str(), &end);
      Status set = end != typing_.c_str() && *end == '\0' ? procedure_.set_operator_rpm(rpm)
                                                          : bad_input("not a number");
      message_ = set ? "" : "tachometer reading refused: " + set.error().message;
      typing_.clear();
      typing_active_ = false;
    }
  }

  Procedure& procedure_;
  Terminal& terminal_;
  bool auto_start_;
  Screen screen_ = Screen::kStart;
  bool help_ = false, quit_ = false;
  int scroll_ = 0;
  size_t index_ = 0;
  std::optional<StepCapture> capture_;
  std::optional<PlacementMonitor> monitor_;  // a live device between steps
  size_t monitor_index_ = 0;
  std::optional<PlacementView> placement_;
  bool source_lost_ = false;  // a live device failed: Enter reconnects
  StepProgress progress_;
  std::vector<std::string> problems_;
  bool confirm_keep_ = false;
  std::string message_, typing_;
  bool typing_active_ = false;
  std::set<size_t> skipped_;
  std::optional<FitReport> report_;
  std::optional<Error> fit_error_;         // why the results have no fit, when they have none
  std::vector<std::string> sensor_lines_;  // the accelerometer's and magnetometer's verdicts
  std::vector<std::string> report_lines_, exported_, noise_lines_;
  StartAdvice advice_;             // the plan advisor's, at the start
  bool results_complete_ = false;  // the fit is beyond a tolerance the advisor's steps reach
  bool confirm_export_ = false;    // 'e' on a fit that is not trustworthy asks first
  std::vector<StaticStepNoise> static_noise_;
  std::optional<Error> static_noise_error_;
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
  Wizard wizard(*procedure, terminal, options.auto_start);
  return wizard.run();
}

}  // namespace gyrocal
