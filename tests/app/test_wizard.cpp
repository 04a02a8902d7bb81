// The wizard's screens as text, and its controller driven by scripted keys on a fake terminal.
#include <gtest/gtest.h>

#include <fmt/format.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <deque>
#include <filesystem>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "app/exit/exit_code.hpp"
#include "app/wizard/scrolling.hpp"
#include "app/wizard/wizard.hpp"
#include "app/wizard/wizard_view.hpp"
#include "core/model/plan.hpp"
#include "io/formats/plan_file.hpp"
#include "tests/support/fit_bench.hpp"
#include "tests/support/pty_device.hpp"
#include "tests/support/test_support.hpp"

namespace gyrocal {
namespace {

bool contains(const std::vector<std::string>& lines, const std::string& text) {
  for (const auto& l : lines)
    if (l.find(text) != std::string::npos) return true;
  return false;
}

TEST(WizardView, SaysWhereToPlaceTheCube) {
  const Plan plan = default_plan();
  EXPECT_EQ(placement_instruction(plan.steps[0]), "X up, flat on the platter (no wedge)");
  EXPECT_EQ(placement_instruction(plan.steps[1]), "X up, on the 30° wedge tilted toward +Z");
  Step flipped = plan.steps[4];
  flipped.principal.sign = -1;
  EXPECT_EQ(placement_instruction(flipped), "−Y up, on the 30° wedge tilted toward +X");
  const auto drawing = cube_drawing(plan.steps[1]);
  EXPECT_TRUE(contains(drawing, "X"));
  EXPECT_TRUE(contains(drawing, "30° wedge"));
}

TEST(WizardView, AStepWaitingForThePlacementAndOneBeingCaptured) {
  const Plan plan = default_plan();
  StepView waiting;
  waiting.plan = &plan;
  waiting.index = 2;
  const auto idle = render(waiting, 100);
  EXPECT_TRUE(contains(idle, "step 3/13  x-z-45"));
  EXPECT_TRUE(contains(idle, "X up, on the 45° wedge tilted toward +Z"));
  EXPECT_TRUE(contains(idle, "Enter: start"));

  StepView capturing = waiting;
  capturing.capturing = true;
  capturing.progress.phase = CapturePhase::kSettling;
  capturing.progress.waiting = "waiting for the platter to settle: 0.80 % > 0.50 % between seconds";
  EXPECT_TRUE(contains(render(capturing, 100), "0.80 % > 0.50 %"));  // never a silent wait

  capturing.progress.phase = CapturePhase::kAveraging;
  capturing.progress.waiting.clear();
  capturing.progress.elapsed_s = 5;
  capturing.progress.duration_s = 20;
  const auto averaging = render(capturing, 100);
  // The status line, above the key line: where the step stands, its bar and the time left.
  ASSERT_GE(averaging.size(), 2u);
  EXPECT_EQ(averaging[averaging.size() - 2],
            "step 3/13 x-z-45 · averaging [##########..............................] 5.0/20.0 s · "
            "15.0 s left");
  for (int width : {80, 40}) {
    const Drawing narrow = render_screen(capturing, width);
    ASSERT_GE(narrow.lines.size(), narrow.fixed_rows);
    const std::string& status = narrow.lines[narrow.lines.size() - narrow.fixed_rows];
    EXPECT_NE(status.find("15.0 s left"), std::string::npos) << width << ": " << status;
    for (const auto& line : narrow.lines)
      EXPECT_LE(display_columns(line), static_cast<size_t>(width));
  }
}

// At 80 columns a check's long reason wraps at its spaces, under the reason's column: every
// word of it is on the screen whole.
TEST(WizardView, CheckReasonsWrapAtWordsAt80Columns) {
  const Plan plan = default_plan();
  StepView v;
  v.plan = &plan;
  v.capturing = true;
  v.progress.phase = CapturePhase::kAveraging;
  v.progress.duration_s = 20;
  v.progress.capture = CaptureSummary{};
  v.progress.reference = ReferenceRate{};
  StepChecks checks;
  checks.rpm = {CheckStatus::kPass, 0.07, 0.5,
                "steady within 0.07%, drift -0.02%, 33.435 rpm, settled after 0.0 s of the "
                "platter's recovery"};
  checks.resolution = {CheckStatus::kWarn, 0.0696, 0.0696,
                       "readings on a lattice of 0.0696 deg/s below the warning threshold (no LSB "
                       "declared in the plan: checks.lsb_dps)"};
  v.progress.checks = checks;
  const Drawing screen = render_screen(v, 80);
  std::string text;
  for (const auto& line : screen.lines) {
    EXPECT_LE(display_columns(line), 80u) << line;
    text += line + " ";
  }
  std::istringstream words(checks.rpm.reason + " " + checks.resolution.reason);
  for (std::string word; words >> word;)
    EXPECT_NE(text.find(" " + word + " "), std::string::npos) << "cut: " << word;
  bool marked = false;
  for (const ToneMark& m : screen.marks)
    marked |= m.tone == Tone::kWarn && screen.lines.at(m.row).substr(m.column, 4) == "WARN";
  EXPECT_TRUE(marked) << "the WARN mark stays on its row";
  EXPECT_EQ(screen.fixed_rows, 2u);
}

TEST(WizardView, AFailedStepSaysWhatWasSeenAndAsksBeforeKeepingIt) {
  const Plan plan = default_plan();
  StepView v;
  v.plan = &plan;
  v.capturing = true;
  v.progress.phase = CapturePhase::kDone;
  v.problems = {"pose fail: y up, tilted 19.9° toward +x; the step expects x up"};
  const auto failed = render(v, 120);
  EXPECT_TRUE(contains(failed, "The step failed its checks:"));
  EXPECT_TRUE(contains(failed, "pose fail"));
  EXPECT_TRUE(contains(failed, "r: redo the step    k: keep it anyway"));
  v.confirm_keep = true;
  EXPECT_TRUE(contains(render(v, 120), "Keep it anyway, with the warning recorded? y: keep"));
}

// The statuses carry their tone in the screen value: the terminal colours the marked columns,
// which hold the status word, and nothing else.
TEST(WizardView, ChecksAndTheVerdictAreMarkedInTheirTones) {
  const Plan plan = default_plan();
  StepView v;
  v.plan = &plan;
  v.capturing = true;
  v.progress.phase = CapturePhase::kAveraging;
  StepChecks checks;
  checks.rpm = {CheckStatus::kFail, 2, 1.5, "rpm fell 2.0% at 3.0 s: something touched it"};
  checks.pose = {CheckStatus::kWarn, 2, 1.5, "x up, tilted 2.0° toward +z"};
  checks.oscillation = {CheckStatus::kPass, 0.1, 2, "no line said FAIL here"};
  v.progress.checks = checks;
  const Drawing screen = render_screen(v, 120);
  std::map<std::string, Tone> marked;
  for (const ToneMark& m : screen.marks) {
    ASSERT_LT(m.row, screen.lines.size());
    marked[screen.lines[m.row].substr(m.column, m.length)] = m.tone;
  }
  EXPECT_EQ(marked.size(), 3u);  // n/a is not coloured, nor a "FAIL" inside a reason
  EXPECT_EQ(marked.at("FAIL"), Tone::kFail);
  EXPECT_EQ(marked.at("WARN"), Tone::kWarn);
  EXPECT_EQ(marked.at("ok"), Tone::kPass);

  FitReport report;
  report.verdict.status = VerdictStatus::kNotTrustworthy;
  ResultsView results;
  results.report = &report;
  results.report_lines = {"gyrocal fit", "verdict: NOT trustworthy", "  - why"};
  const Drawing done = render_screen(results, 120);
  ASSERT_EQ(done.marks.size(), 1u);
  EXPECT_EQ(done.lines[done.marks[0].row], "verdict: NOT trustworthy");
  EXPECT_EQ(done.marks[0].tone, Tone::kFail);
}

TEST(WizardView, AsciiTerminalsGetEveryScreenSpelledOut) {
  const Plan plan = default_plan();
  StepView v;
  v.plan = &plan;
  v.index = 1;
  v.capturing = true;
  v.progress.phase = CapturePhase::kAveraging;
  v.progress.duration_s = 20;
  for (int k = 0; k < 100; ++k) v.progress.spectrum_hz.push_back(0.05 * k);
  v.progress.spectrum_dps_per_sqrt_hz = {std::vector<double>(100, 0.01),
                                         std::vector<double>(100, 0.02),
                                         std::vector<double>(100, 0.03)};
  v.progress.spectrum_dps_per_sqrt_hz[0][15] = 1;
  for (const WizardView& view : {WizardView(v), WizardView(StartView{}), WizardView(HelpView{})}) {
    const auto lines = render(view, 80, false);
    ASSERT_LE(lines.size(), 40u);
    for (const auto& line : lines) {
      EXPECT_LE(line.size(), 80u) << line;
      for (unsigned char c : line) EXPECT_LT(c, 0x80) << line;
    }
  }
  EXPECT_TRUE(contains(render(v, 80, false), "X up, on the 30 deg wedge tilted toward +Z"));
  EXPECT_EQ(to_ascii("−Y up, 30° ▇ τ"), "-Y up, 30 deg * tau");
  EXPECT_EQ(to_ascii("ℵ"), "?");
}

TEST(WizardView, LongMessagesWrapAndALiveDeviceSaysWhatItWaitsFor) {
  const Plan plan = default_plan();
  StepView v;
  v.plan = &plan;
  v.note =
      "the device stopped; press Enter to reconnect\nsource 'serial:/dev/ttyACM0,format=csv': "
      "reading /dev/ttyACM0 failed: the other end closed (unplugged?); the steps already "
      "captured are saved";
  PlacementView placement;
  placement.rate_hz = 49.98;
  placement.rate_dps = 198.7;
  placement.pose.reason = "x up, 0.4° from the step's up axis";
  placement.waiting = "waiting for the platter to settle: 0.81 % > 0.50 %";
  v.placement = placement;
  const auto lines = render(v, 80, true);
  std::string all;
  for (const auto& line : lines) {
    EXPECT_LE(line.size(), 120u);
    all += line + " ";
  }
  for (const char* words : {"press Enter to reconnect", "(unplugged?);", "captured are saved",
                            "49.98 Hz seen", "waiting for the platter to settle: 0.81 % > 0.50 %"})
    EXPECT_NE(all.find(words), std::string::npos) << words << "\n" << all;
}

TEST(WizardView, TheAllanChartFallsAsWhiteNoiseDoes) {
  std::array<std::vector<AllanPoint>, 3> curves;
  for (int a = 0; a < 3; ++a)
    for (double tau = 0.02; tau < 700; tau *= 2) {
      AllanPoint p;
      p.tau_s = tau;
      p.adev = (0.03 + 0.01 * a) / std::sqrt(tau);
      curves[a].push_back(p);
    }
  const auto lines = allan_chart(curves, 60, 12);
  ASSERT_EQ(lines.size(), 14u);
  // The first row's marks are at the short taus, the last row's at the long ones.
  const size_t top = lines.front().find_first_of("xyz*"), bottom = lines[11].find_last_of("xyz*");
  ASSERT_NE(top, std::string::npos) << lines.front();
  ASSERT_NE(bottom, std::string::npos) << lines[11];
  EXPECT_LT(top, 20u);
  EXPECT_GT(bottom, 50u);
  EXPECT_TRUE(contains(lines, "1e-1 |")) << "the decades are labelled";
  EXPECT_NE(lines.back().find("0.02 s"), std::string::npos) << lines.back();
  EXPECT_TRUE(allan_chart({}, 60, 12).empty());
}

TEST(WizardView, TheSpectrumRowShowsTheLine) {
  std::vector<double> asd(100, 0.01);
  asd[15] = 1.0;  // 0.75 Hz at 0.05 Hz per bin
  std::vector<double> hz;
  for (int k = 0; k < 100; ++k) hz.push_back(0.05 * k);
  const std::string row = spectrum_row(asd, hz, 5.0, 50);
  size_t columns = 0;
  for (unsigned char c : row) columns += (c & 0xC0) != 0x80;
  EXPECT_EQ(columns, 50u);
  EXPECT_NE(row.find("█"), std::string::npos);
}

// Keys handed out to blocking reads; none while a step is being captured (read_key(0)).
// A screen taller than the terminal: the body scrolls (held within it), the status and key
// lines stay at the bottom with the hint on them, and the tones follow their rows.
TEST(WizardView, ATallScreenScrollsItsBodyAndKeepsItsStatusAndKeyLines) {
  Drawing screen;
  for (int i = 0; i < 30; ++i) screen.lines.push_back(fmt::format("line {}", i));
  screen.lines.push_back("status");
  screen.lines.push_back("keys");
  screen.fixed_rows = 2;
  screen.marks = {{.row = 12, .column = 0, .length = 4, .tone = Tone::kFail},
                  {.row = 31, .column = 0, .length = 4, .tone = Tone::kPass}};
  int scroll = 10;
  const Drawing window = scrolled(screen, scroll, 60, 10, true);
  ASSERT_EQ(window.lines.size(), 10u);
  EXPECT_EQ(window.lines.front(), "line 10");
  EXPECT_EQ(window.lines[7], "line 17");
  EXPECT_EQ(window.lines[8], "status");
  EXPECT_EQ(window.lines[9], "keys    ↑↓ PgUp PgDn: more");
  ASSERT_EQ(window.marks.size(), 2u);
  EXPECT_EQ(window.marks[0].row, 2u);
  EXPECT_EQ(window.marks[1].row, 9u);

  scroll = 100;  // past the end: the last page
  EXPECT_EQ(scrolled(screen, scroll, 60, 10, false).lines.front(), "line 22");
  EXPECT_EQ(scroll, 22);
  scroll = 5;  // a terminal tall enough: all of it, unscrolled
  EXPECT_EQ(scrolled(screen, scroll, 60, 40, true).lines, screen.lines);
  EXPECT_EQ(scroll, 0);
}

class ScriptedTerminal : public Terminal {
 public:
  explicit ScriptedTerminal(std::deque<int> keys) : keys_(std::move(keys)) {}
  void draw(const Drawing& screen) override { screens.push_back(screen.lines); }
  int width() const override { return 120; }
  int height() const override { return 60; }
  int read_key(int timeout_ms) override {
    if (timeout_ms == 0 || keys_.empty()) return keys_.empty() ? 'q' : kNoKey;
    const int k = keys_.front();
    keys_.pop_front();
    return k;
  }
  std::vector<std::vector<std::string>> screens;
  // Whether any screen drawn so far showed `text`.
  bool showed(const std::string& text) const {
    for (const auto& s : screens)
      if (contains(s, text)) return true;
    return false;
  }

 private:
  std::deque<int> keys_;
};

// A wizard on a new session in `dir` from `source` (not paced: the simulator is instant).
WizardOptions on_sim(const testing::TempDir& dir, const std::string& source = "sim") {
  WizardOptions options;
  options.procedure.session_dir = dir / "s";
  options.procedure.source = source;
  options.history.path = dir / "history.sqlite";
  return options;
}

TEST(Wizard, CapturesEveryStepFitsExportsAndQuits) {
  testing::TempDir dir;
  std::deque<int> keys = {Terminal::kEnter};  // the start screen
  for (size_t i = 0; i < default_plan().steps.size(); ++i)
    keys.push_back(Terminal::kEnter);  // place and start each step
  keys.push_back('e');
  keys.push_back('q');
  ScriptedTerminal terminal(keys);
  const auto code = run_wizard(on_sim(dir), terminal);
  ASSERT_TRUE(code.ok()) << code.error().message;
  EXPECT_EQ(*code, 0);
  EXPECT_TRUE(terminal.showed("plan 'default' predicts gains ±"));
  EXPECT_TRUE(terminal.showed("verdict: trustworthy"));
  EXPECT_TRUE(terminal.showed("precision: gains ok"));
  EXPECT_TRUE(terminal.showed("biases ok"));
  EXPECT_TRUE(std::filesystem::exists(dir / "s/gyro_cal.h"));
  EXPECT_TRUE(std::filesystem::exists(dir / "s/gyro_cal.json"));
  EXPECT_NE(testing::read_text(dir / "s/gyro_cal.h").find("#define GYROCAL_TRUSTWORTHY 1"),
            std::string::npos);
  const auto session = nlohmann::json::parse(testing::read_text(dir / "s/session.json"));
  for (const auto& step : session["steps"]) EXPECT_EQ(step["status"], "done") << step["id"];
  // The trustworthy fit and the export are in the device's history, and the screen said so.
  EXPECT_TRUE(terminal.showed("history: calibration #1 of sim recorded"));
  auto history = HistoryDb::open(dir / "history.sqlite", false);
  ASSERT_TRUE(history.ok()) << history.error().message;
  auto entries = history->entries("sim");
  ASSERT_TRUE(entries.ok());
  ASSERT_EQ(entries->size(), 2u);
  EXPECT_EQ((*entries)[0].kind, "run");
  EXPECT_EQ((*entries)[1].kind, "export");
  EXPECT_EQ((*entries)[1].format, "wizard");
}

// The seed's nine steps cannot pin the biases: the start screen says so with the step that
// would, the results say the biases are beyond tolerance, and `e` asks before exporting.
TEST(Wizard, TheSeedPlanIsNotTrustworthyAndExportAsksFirst) {
  testing::TempDir dir;
  std::deque<int> keys = {Terminal::kEnter};
  for (size_t i = 0; i < seed_plan().steps.size(); ++i) keys.push_back(Terminal::kEnter);
  keys.push_back('e');
  keys.push_back('n');  // not exported
  keys.push_back('q');
  ScriptedTerminal terminal(keys);
  WizardOptions options = on_sim(dir);
  options.procedure.plan = "seed";
  const auto code = run_wizard(options, terminal);
  ASSERT_TRUE(code.ok()) << code.error().message;
  EXPECT_EQ(*code, kExitUntrustworthy);
  EXPECT_TRUE(terminal.showed("note: plan 'seed' predicts bias bx, bias by, bias bz"));
  EXPECT_TRUE(terminal.showed("verdict: NOT trustworthy"));
  EXPECT_TRUE(terminal.showed("biases BEYOND tolerance"));
  EXPECT_TRUE(terminal.showed("Export it anyway, marked GYROCAL_TRUSTWORTHY 0?"));
  EXPECT_FALSE(std::filesystem::exists(dir / "s/gyro_cal.h"));

  ScriptedTerminal again({Terminal::kEnter, 'e', 'y', 'q'});
  WizardOptions resumed = on_sim(dir);
  ASSERT_TRUE(run_wizard(resumed, again).ok());
  ASSERT_TRUE(std::filesystem::exists(dir / "s/gyro_cal.h"))
      << testing::join_lines(again.screens.back());
  const std::string header = testing::read_text(dir / "s/gyro_cal.h");
  EXPECT_NE(header.find("#define GYROCAL_TRUSTWORTHY 0"), std::string::npos);
  EXPECT_NE(header.find("#define GYROCAL_BIAS_WITHIN_TOLERANCE 0"), std::string::npos);
  const auto json = nlohmann::json::parse(testing::read_text(dir / "s/gyro_cal.json"));
  EXPECT_FALSE(json["verdict"]["precision"]["bias"]["ok"].get<bool>());
  EXPECT_TRUE(json["verdict"]["precision"]["gain"]["ok"].get<bool>());
}

// The seed's plan stays at hand on the start screen: `p` switches a new session between the
// default plan and the seed's nine steps, before anything is captured.
TEST(Wizard, TheStartScreenSwitchesBetweenTheDefaultAndTheSeedPlan) {
  testing::TempDir dir;
  std::deque<int> keys = {'p', 'p', 'p', Terminal::kEnter};
  for (size_t i = 0; i < seed_plan().steps.size(); ++i) keys.push_back(Terminal::kEnter);
  keys.push_back('q');
  ScriptedTerminal terminal(keys);
  const auto code = run_wizard(on_sim(dir), terminal);
  ASSERT_TRUE(code.ok()) << code.error().message;
  EXPECT_TRUE(terminal.showed("plan      default (13 steps)    p: the seed plan instead"));
  EXPECT_TRUE(terminal.showed("plan      seed (9 steps)    p: the default plan instead"));
  EXPECT_TRUE(terminal.showed("plan 'seed' for this session"));
  EXPECT_EQ(*code, kExitUntrustworthy);  // the seed's biases
  const auto session = nlohmann::json::parse(testing::read_text(dir / "s/session.json"));
  EXPECT_EQ(session["plan"]["name"], "seed");
  EXPECT_EQ(session["steps"].size(), 9u);
}

// The seed's plan at the bench: the start screen offers the advisor's completion, `c` adds
// it to the session's plan (stored: a resumed wizard has it), and the fit reaches every
// tolerance.
TEST(Wizard, TheStartScreenCompletesThePlanAndAResumeKeepsIt) {
  testing::TempDir dir;
  WizardOptions options = on_sim(dir);
  options.procedure.plan = "seed";
  ScriptedTerminal first({'c', Terminal::kEnter, Terminal::kEnter, Terminal::kEnter, 'q'});
  ASSERT_TRUE(run_wizard(options, first).ok());
  EXPECT_TRUE(first.showed("c: complete the plan")) << testing::join_lines(first.screens.front());
  EXPECT_TRUE(first.showed("added to this session's plan: static (add a static step (20 s"));
  const auto session = nlohmann::json::parse(testing::read_text(dir / "s/session.json"));
  ASSERT_EQ(session["plan_extensions"].size(), 1u);
  EXPECT_EQ(session["plan_extensions"][0]["steps"], nlohmann::json::array({"static"}));
  EXPECT_EQ(session["steps"].size(), 10u);

  std::deque<int> keys = {Terminal::kEnter};
  for (int i = 0; i < 8; ++i) keys.push_back(Terminal::kEnter);
  keys.push_back('q');
  ScriptedTerminal resumed(keys);
  const auto code = run_wizard(options, resumed);  // --plan seed again: the plan it was made with
  ASSERT_TRUE(code.ok()) << code.error().message;
  EXPECT_EQ(*code, 0);
  EXPECT_TRUE(resumed.showed("plan      seed (10 steps)"));
  EXPECT_TRUE(resumed.showed("resumed: 2 of 10 steps done"));
  EXPECT_TRUE(resumed.showed("verdict: trustworthy"));
  EXPECT_TRUE(resumed.showed("biases ok"));
}

// After a fit beyond a tolerance the results offer the steps that would reach it: `c` adds
// them, captures them now and fits again.
TEST(Wizard, TheResultsCaptureTheStepThatReachesTheToleranceAndFitAgain) {
  testing::TempDir dir;
  WizardOptions options = on_sim(dir);
  options.procedure.plan = "seed";
  std::deque<int> keys = {Terminal::kEnter};
  for (size_t i = 0; i < seed_plan().steps.size(); ++i) keys.push_back(Terminal::kEnter);
  keys.push_back('c');
  keys.push_back(Terminal::kEnter);  // the added static step
  keys.push_back('q');
  ScriptedTerminal terminal(keys);
  const auto code = run_wizard(options, terminal);
  ASSERT_TRUE(code.ok()) << code.error().message;
  EXPECT_TRUE(terminal.showed("verdict: NOT trustworthy"));
  EXPECT_TRUE(terminal.showed("c: complete the plan with the steps the fit calls for"));
  EXPECT_TRUE(terminal.showed("step 10/10  static"));
  EXPECT_TRUE(contains(terminal.screens.back(), "verdict: trustworthy"))
      << testing::join_lines(terminal.screens.back());
  EXPECT_EQ(*code, 0);
}

// On a replay the wizard reads a step's log when that step is captured: its first screen comes
// at once, and a broken log is said at its own step, not before the wizard has opened.
TEST(Wizard, AReplayIsReadStepByStepNotAtOpen) {
  testing::TempDir dir;
  {
    ProcedureOptions sim;
    sim.session_dir = dir / "a";
    sim.source = "sim";
    auto recorded = Procedure::open(sim);
    ASSERT_TRUE(recorded.ok()) << recorded.error().message;
    for (size_t i = 0; i < recorded->plan().steps.size(); ++i)
      ASSERT_TRUE(recorded->capture(i).ok());
  }
  testing::write_text(dir / "a/steps/z-y-45.csv", "t,gx,gy,gz\nnot,a,number,here\n");
  ScriptedTerminal terminal({'q'});
  const auto code = run_wizard(on_sim(dir, "replay:" + dir / "a/steps"), terminal);
  ASSERT_TRUE(code.ok()) << code.error().message;
  EXPECT_TRUE(terminal.showed("gyrocal wizard"));
  // `run` reads every log first and refuses the replay before writing anything.
  ProcedureOptions replay;
  replay.session_dir = dir / "r";
  replay.source = "replay:" + dir / "a/steps";
  auto run = Procedure::open(replay);
  ASSERT_FALSE(run.ok());
  EXPECT_NE(run.error().message.find("z-y-45"), std::string::npos) << run.error().message;
}

TEST(Wizard, AStaticStepGetsItsAllanCurveAndAnImuYaml) {
  testing::TempDir dir;
  const Plan plan = testing::seed_plan_with_still_step(120);
  testing::write_text(dir / "plan.toml", plan_to_toml(plan));
  std::deque<int> keys = {Terminal::kEnter};
  for (size_t i = 0; i < plan.steps.size(); ++i) keys.push_back(Terminal::kEnter);
  keys.push_back('e');
  // The results run past one screen (the three sensors' verdicts first): the operator pages.
  keys.push_back(Terminal::kPageDown);
  keys.push_back('q');
  ScriptedTerminal terminal(keys);
  WizardOptions options = on_sim(dir);
  options.procedure.plan = dir / "plan.toml";
  ASSERT_TRUE(run_wizard(options, terminal).ok());
  EXPECT_TRUE(terminal.showed("static step still: overlapping Allan deviation"))
      << testing::join_lines(terminal.screens.back());
  EXPECT_TRUE(terminal.showed("imu.yaml"));
  const std::string yaml = testing::read_text(dir / "s/imu.yaml");
  EXPECT_NE(yaml.find("gyroscope_noise_density"), std::string::npos);
  // The simulator's accelerometer, 0.003 g a sample at 50 Hz: 4.2e-4 g/√Hz, 4.2e-3 m/s²/√Hz.
  EXPECT_NE(yaml.find("accelerometer_noise_density: 4."), std::string::npos) << yaml;
}

TEST(Wizard, ASuspectStepIsRedoneWithItsNumberKey) {
  // The wrong wedge under x-z-45 (30° instead of 45°): its pose check fails, the operator
  // keeps it anyway (k, then y), the fit names it suspect, and key 1 goes to it.
  testing::TempDir dir;
  std::deque<int> keys = {Terminal::kEnter};
  for (size_t i = 0; i < default_plan().steps.size(); ++i) {
    keys.push_back(Terminal::kEnter);
    if (i == 2) {
      keys.push_back('k');
      keys.push_back('y');
    }
  }
  keys.push_back('1');
  keys.push_back('q');
  ScriptedTerminal terminal(keys);
  const auto code = run_wizard(on_sim(dir, "sim,tilt.x-z-45=30"), terminal);
  ASSERT_TRUE(code.ok());
  EXPECT_EQ(*code, 3);  // not trustworthy
  EXPECT_TRUE(terminal.showed("1: x-z-45")) << testing::join_lines(terminal.screens.back());
  ASSERT_FALSE(terminal.screens.empty());
  EXPECT_TRUE(contains(terminal.screens.back(), "step 3/13  x-z-45")) << terminal.screens.back()[0];
  EXPECT_TRUE(contains(terminal.screens.back(), "redo the suspect step x-z-45"));
  // The kept step's warning is in the session.
  const auto session = nlohmann::json::parse(testing::read_text(dir / "s/session.json"));
  EXPECT_EQ(session["steps"][2]["status"], "done");
  EXPECT_NE(session["steps"][2]["source_notes"].dump().find("kept by the operator"),
            std::string::npos);
}

TEST(Wizard, QuittingSavesTheSessionAndResumingStartsAtTheFirstStepNotDone) {
  testing::TempDir dir;
  WizardOptions options = on_sim(dir);
  {
    ScriptedTerminal first({Terminal::kEnter, Terminal::kEnter, Terminal::kEnter, 'q'});
    const auto code = run_wizard(options, first);
    ASSERT_TRUE(code.ok());
  }
  options.procedure.source.reset();
  ScriptedTerminal second({Terminal::kEnter, 'q'});
  ASSERT_TRUE(run_wizard(options, second).ok());
  EXPECT_TRUE(second.showed("resumed: 2 of 13 steps done"));
  EXPECT_TRUE(second.showed("step 3/13  x-z-45"));
}

// A terminal whose operator presses `keys`, then waits (no key, as the time passes) until a
// screen shows `until`, then quits; or quits after `limit`.
class WaitingTerminal : public Terminal {
 public:
  WaitingTerminal(std::deque<int> keys, std::string until, std::chrono::seconds limit)
      : keys_(std::move(keys)),
        until_(std::move(until)),
        deadline_(std::chrono::steady_clock::now() + limit) {}
  void draw(const Drawing& screen) override {
    screens.push_back(screen.lines);
    if (on_draw) on_draw(screen.lines);
  }
  int width() const override { return 120; }
  int height() const override { return 60; }
  int read_key(int timeout_ms) override {
    if (!screens.empty() && contains(screens.back(), until_)) reached = true;
    if (reached || std::chrono::steady_clock::now() > deadline_) return 'q';
    if (!keys_.empty() && timeout_ms > 0) {
      const int k = keys_.front();
      keys_.pop_front();
      return k;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(timeout_ms));
    return kNoKey;
  }
  bool showed(const std::string& text) const {
    for (const auto& s : screens)
      if (contains(s, text)) return true;
    return false;
  }
  std::vector<std::vector<std::string>> screens;
  bool reached = false;
  std::function<void(const std::vector<std::string>&)> on_draw;  // after each screen is drawn

 private:
  std::deque<int> keys_;
  std::string until_;
  std::chrono::steady_clock::time_point deadline_;
};

// A serial IMU on a pty, played by the simulator (play_live_bench): with --auto each step
// starts by itself once the cube is seen placed and the platter settled.
TEST(Wizard, OnALiveDeviceEachStepStartsWhenTheCubeIsPlaced) {
  testing::TempDir dir;
  testing::PtyDevice device;
  testing::play_live_bench(device, dir / "plan.toml");
  WizardOptions options = on_sim(dir, "serial:" + device.path() + ",format=csv,stall_s=20");
  options.procedure.plan = dir / "plan.toml";
  options.auto_start = true;
  WaitingTerminal terminal({Terminal::kEnter}, "results", std::chrono::seconds(90));
  const auto code = run_wizard(options, terminal);
  device.stop();
  ASSERT_TRUE(code.ok()) << code.error().message;
  EXPECT_TRUE(terminal.reached) << "the wizard did not reach its results";
  EXPECT_TRUE(terminal.showed("Hz seen"));
  EXPECT_TRUE(terminal.showed("waiting for "));
  const auto session = nlohmann::json::parse(testing::read_text(dir / "s/session.json"));
  for (const auto& step : session["steps"]) EXPECT_EQ(step["status"], "done") << step["id"];
}

// The device unplugged mid-step (once the step has counted samples, whatever the machine's
// load): the screen says so and what to do, nothing of the step is stored, and the samples
// read before are kept apart for diagnosis.
TEST(Wizard, AnUnpluggedDeviceIsSaidAndItsSamplesAreKeptApart) {
  testing::TempDir dir;
  auto device = std::make_unique<testing::PtyDevice>();
  device->play([](int i) { return fmt::format("{},1,-200,3,0,0,1\n", i * 0.02); },
               std::chrono::milliseconds(2), 100000);
  WizardOptions options = on_sim(dir, "serial:" + device->path() + ",format=csv");
  WaitingTerminal terminal({Terminal::kEnter, Terminal::kEnter}, "press Enter to reconnect",
                           std::chrono::seconds(60));
  bool unplugged = false;
  terminal.on_draw = [&](const std::vector<std::string>& lines) {
    if (!unplugged && contains(lines, "averaging")) {
      device->unplug();
      unplugged = true;
    }
  };
  const auto code = run_wizard(options, terminal);
  ASSERT_TRUE(code.ok()) << code.error().message;
  ASSERT_FALSE(terminal.screens.empty());
  std::string last;
  for (const auto& line : terminal.screens.back()) last += line + "\n";
  EXPECT_TRUE(terminal.reached) << last;
  EXPECT_TRUE(terminal.showed("unplugged?")) << last;
  EXPECT_TRUE(terminal.showed("kept in")) << last;
  const auto session = nlohmann::json::parse(testing::read_text(dir / "s/session.json"));
  EXPECT_EQ(session["steps"][0]["status"], "pending");
  EXPECT_FALSE(std::filesystem::exists(dir / "s/steps/x-z-0.csv.part"));
  EXPECT_FALSE(std::filesystem::exists(dir / "s/steps/x-z-0.csv"));
  const std::string kept = testing::read_text(dir / "s/steps/x-z-0.csv.failed");
  EXPECT_TRUE(kept.starts_with("t,gx,gy,gz")) << kept.substr(0, 80);
  EXPECT_GT(std::count(kept.begin(), kept.end(), '\n'), 2);
}

}  // namespace
}  // namespace gyrocal
