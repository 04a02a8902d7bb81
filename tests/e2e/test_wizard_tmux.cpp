// The wizard on a real terminal: the binary in a tmux session, driven by keys, read back from
// the screen.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <thread>
#include <tuple>

#include "core/model/plan.hpp"
#include "tests/support/test_support.hpp"

namespace gyrocal {
namespace {

class Tmux {
 public:
  // A server of its own each: one shutting down (kill-server returns before it has gone)
  // must not take the next one's session with it.
  explicit Tmux(const std::string& command, int columns = 120, int rows = 60)
      : socket_("gyrocal-test-" + std::to_string(::getpid()) + "-" + std::to_string(next_++)) {
    testing::run_command(
        fmt::format("tmux -L {} new-session -d -x {} -y {} '{}'", socket_, columns, rows, command));
  }
  ~Tmux() { testing::run_command("tmux -L " + socket_ + " kill-server"); }
  std::string screen() const {
    return testing::run_command("tmux -L " + socket_ + " capture-pane -p").out;
  }
  // The screen with its colours as escape sequences.
  std::string screen_in_colour() const {
    return testing::run_command("tmux -L " + socket_ + " capture-pane -p -e").out;
  }
  void keys(const std::string& keys) const {
    testing::run_command("tmux -L " + socket_ + " send-keys " + keys);
  }
  void resize(int columns, int rows) const {
    testing::run_command("tmux -L " + socket_ + " resize-window -x " + std::to_string(columns) +
                         " -y " + std::to_string(rows));
  }
  // The screen once it shows `text`, or empty after `seconds`.
  std::string wait_for(const std::string& text, double seconds = 60) const {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < end) {
      std::string s = screen();
      if (s.find(text) != std::string::npos) return s;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return {};
  }

 private:
  static inline int next_ = 0;
  std::string socket_;
};

// Whether `path` holds a whole line within `seconds`: the shell creates the file before it
// writes to it, so existing is not enough.
bool wait_for_file(const std::string& path, double seconds = 20) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  auto written = [&] {
    const std::string text = testing::read_text(path);
    return !text.empty() && text.back() == '\n';
  };
  while (!written() && std::chrono::steady_clock::now() < end)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  return written();
}

TEST(WizardTmux, AnOperatorRunThroughEveryStepOnARealTerminal) {
  testing::TempDir dir;
  const std::string session = dir / "s";
  Tmux tmux(std::string(GYROCAL_BINARY) + " wizard --source sim,realtime=1,speed=40 --session " +
            session + "; echo $? > " + dir / "exit_code" + "; sleep 60");
  ASSERT_FALSE(tmux.wait_for("Enter: begin", 10).empty()) << tmux.screen();
  EXPECT_NE(tmux.screen().find("session   " + session + " (new)"), std::string::npos);
  tmux.keys("Enter");
  ASSERT_FALSE(tmux.wait_for("X up, flat on the platter").empty()) << tmux.screen();
  tmux.keys("Enter");
  // The live panel while the step is averaged: the reference, the checks, the progress bar.
  const std::string live = tmux.wait_for("averaging [", 10);
  ASSERT_FALSE(live.empty()) << tmux.screen();
  EXPECT_NE(live.find("reference"), std::string::npos) << live;
  EXPECT_NE(live.find("rpm "), std::string::npos) << live;
  EXPECT_NE(live.find("s left"), std::string::npos) << live;
  // The checks' statuses in colour: green and bold "ok" (the screen value marks them).
  EXPECT_NE(tmux.screen_in_colour().find("\033[32mok"), std::string::npos);
  const int steps = static_cast<int>(default_plan().steps.size());
  for (int step = 2; step <= steps; ++step) {
    ASSERT_FALSE(tmux.wait_for(fmt::format("step {}/{}", step, steps)).empty()) << tmux.screen();
    ASSERT_FALSE(tmux.wait_for("Enter: start").empty()) << tmux.screen();
    tmux.keys("Enter");
  }
  ASSERT_FALSE(tmux.wait_for("gyrocal fit: plan 'default'").empty()) << tmux.screen();
  // The results open on the verdict and each group's precision.
  const std::string results = tmux.screen();
  EXPECT_NE(results.find("verdict: trustworthy"), std::string::npos) << results;
  EXPECT_NE(results.find("precision: gains ok"), std::string::npos) << results;
  tmux.keys("e");
  ASSERT_FALSE(tmux.wait_for("gyro_cal.h").empty()) << tmux.screen();
  tmux.keys("q");
  ASSERT_TRUE(wait_for_file(dir / "exit_code"));
  EXPECT_EQ(testing::read_text(dir / "exit_code"), "0\n");
  const auto j = nlohmann::json::parse(testing::read_text(session + "/session.json"));
  for (const auto& step : j["steps"]) EXPECT_EQ(step["status"], "done") << step["id"];
  EXPECT_TRUE(std::filesystem::exists(session + "/gyro_cal.h"));
}

TEST(WizardTmux, TheExportedFitIsRunsOnTheSameSeed) {
  testing::TempDir dir;
  const std::string session = dir / "w";
  Tmux tmux(std::string(GYROCAL_BINARY) +
            " wizard --auto --source sim,seed=7,realtime=1,speed=50 "
            "--session " +
            session + "; echo $? > " + dir / "exit_code" + "; sleep 60");
  ASSERT_FALSE(tmux.wait_for("Enter: begin", 10).empty()) << tmux.screen();
  tmux.keys("Enter");
  ASSERT_FALSE(tmux.wait_for("gyrocal fit: plan 'default'").empty()) << tmux.screen();
  tmux.keys("e");
  ASSERT_FALSE(tmux.wait_for("gyro_cal.json").empty()) << tmux.screen();
  tmux.keys("q");
  ASSERT_TRUE(wait_for_file(dir / "exit_code"));
  const auto run = testing::run_command(
      std::string(GYROCAL_BINARY) + " run --source sim,seed=7 --session " + dir / "r" + " --json");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto wizard_fit = nlohmann::json::parse(testing::read_text(session + "/gyro_cal.json"));
  const auto run_fit = nlohmann::json::parse(run.out);
  for (const char* key : {"gain", "bias_dps"})
    for (int i = 0; i < 3; ++i)
      EXPECT_DOUBLE_EQ(wizard_fit[key][i].get<double>(), run_fit[key][i].get<double>()) << key;
  EXPECT_EQ(wizard_fit["std"], run_fit["std"]);
}

TEST(WizardTmux, KilledMidStepItResumesAtTheInterruptedStep) {
  testing::TempDir dir;
  const std::string session = dir / "s";
  {
    Tmux tmux(std::string(GYROCAL_BINARY) + " wizard --source sim,realtime=1,speed=20 --session " +
              session + "; sleep 60");
    ASSERT_FALSE(tmux.wait_for("Enter: begin", 10).empty());
    tmux.keys("Enter");
    for (int step = 1; step <= 2; ++step) {
      ASSERT_FALSE(tmux.wait_for("step " + std::to_string(step) + "/13").empty());
      ASSERT_FALSE(tmux.wait_for("Enter: start").empty());
      tmux.keys("Enter");
    }
    ASSERT_FALSE(tmux.wait_for("step 3/13").empty());
    ASSERT_FALSE(tmux.wait_for("Enter: start").empty());
    tmux.keys("Enter");
    ASSERT_FALSE(tmux.wait_for("averaging [").empty()) << tmux.screen();
    testing::run_command("pkill -9 -f 'wizard --source sim,realtime=1,speed=20 --session " +
                         session + "'");
  }
  Tmux again(std::string(GYROCAL_BINARY) + " wizard --session " + session + "; sleep 60");
  ASSERT_FALSE(again.wait_for("resumed: 2 of 13 steps done", 10).empty()) << again.screen();
  again.keys("Enter");
  ASSERT_FALSE(again.wait_for("step 3/13  x-z-45").empty()) << again.screen();
  for (const auto& e : std::filesystem::directory_iterator(session + "/steps"))
    EXPECT_NE(e.path().extension(), ".part") << e.path();
  again.keys("q");
}

// The seed's plan on a real terminal: the start screen offers the advisor's step, `c` adds
// it, the operator quits after two steps, the resumed session has it, and the fit after it
// reaches every tolerance.
TEST(WizardTmux, TheStartScreenOfferCompletesThePlanAndAResumeKeepsIt) {
  testing::TempDir dir;
  const std::string session = dir / "s";
  const std::string wizard =
      std::string(GYROCAL_BINARY) + " wizard --source sim,realtime=1,speed=40 ";
  {
    Tmux tmux(wizard + "--plan seed --session " + session + "; echo $? > " + dir / "first_exit" +
              "; sleep 60");
    ASSERT_FALSE(tmux.wait_for("c: complete the plan", 10).empty()) << tmux.screen();
    tmux.keys("c");
    ASSERT_FALSE(tmux.wait_for("added to this session's plan: static").empty()) << tmux.screen();
    tmux.keys("Enter");
    for (int step = 1; step <= 2; ++step) {
      ASSERT_FALSE(tmux.wait_for(fmt::format("step {}/10", step)).empty()) << tmux.screen();
      ASSERT_FALSE(tmux.wait_for("Enter: start").empty()) << tmux.screen();
      tmux.keys("Enter");
    }
    ASSERT_FALSE(tmux.wait_for("step 3/10").empty()) << tmux.screen();
    tmux.keys("q");
    ASSERT_TRUE(wait_for_file(dir / "first_exit")) << tmux.screen();
  }
  Tmux again(wizard + "--session " + session + "; echo $? > " + dir / "exit_code" + "; sleep 60");
  ASSERT_FALSE(again.wait_for("resumed: 2 of 10 steps done", 10).empty()) << again.screen();
  EXPECT_NE(again.screen().find("seed (10 steps)"), std::string::npos) << again.screen();
  again.keys("Enter");
  for (int step = 3; step <= 10; ++step) {
    ASSERT_FALSE(again.wait_for(fmt::format("step {}/10", step)).empty()) << again.screen();
    ASSERT_FALSE(again.wait_for("Enter: start").empty()) << again.screen();
    again.keys("Enter");
  }
  ASSERT_FALSE(again.wait_for("verdict: trustworthy").empty()) << again.screen();
  EXPECT_NE(again.screen().find("biases ok"), std::string::npos) << again.screen();
  again.keys("q");
  ASSERT_TRUE(wait_for_file(dir / "exit_code"));
  EXPECT_EQ(testing::read_text(dir / "exit_code"), "0\n");
}

// The screen's lines.
std::vector<std::string> rows_of(const std::string& screen) {
  std::vector<std::string> rows;
  std::istringstream in(screen);
  for (std::string line; std::getline(in, line);) rows.push_back(line);
  while (!rows.empty() && rows.back().find_first_not_of(' ') == std::string::npos) rows.pop_back();
  return rows;
}

// The words of a screen: runs of letters, three or more.
std::set<std::string> words_of(const std::string& screen) {
  std::set<std::string> words;
  std::string word;
  for (char c : screen + " ") {
    if (std::isalpha(static_cast<unsigned char>(c))) {
      word += c;
      continue;
    }
    if (word.size() >= 3) words.insert(word);
    word.clear();
  }
  return words;
}

// Every screen of the first step captured at one size (and, with `resize_to`, resized to that
// size once averaging): the status line with the time left and the key line on every one,
// every line within the width, and the words of all of them.
struct StepScreens {
  std::vector<std::string> screens;  // the step screens seen at the final size
  std::set<std::string> words;
};

StepScreens watch_first_step(const testing::TempDir& dir, const std::string& name, int columns,
                             int rows, std::optional<std::pair<int, int>> resize_to = {}) {
  Tmux tmux(std::string(GYROCAL_BINARY) + " wizard --source sim,realtime=1,speed=4 --session " +
                dir / name + "; sleep 60",
            columns, rows);
  StepScreens seen;
  if (tmux.wait_for("Enter: begin", 10).empty()) return seen;
  tmux.keys("Enter");
  if (tmux.wait_for("Enter: start").empty()) return seen;
  tmux.keys("Enter");
  if (tmux.wait_for("averaging [").empty()) return seen;
  if (resize_to) {
    tmux.resize(resize_to->first, resize_to->second);
    std::tie(columns, rows) = *resize_to;
  }
  // Until the next step's placement shows, every screen: those at the final size are judged.
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (std::chrono::steady_clock::now() < end) {
    const std::string screen = tmux.screen();
    if (screen.find("step 2/13") != std::string::npos) break;
    const auto lines = rows_of(screen);
    // Drawn at this size: the whole status line is on one row (a frame from before a resize,
    // clipped by tmux, has lost its end).
    const bool drawn = std::any_of(lines.begin(), lines.end(), [](const std::string& l) {
      return l.find("averaging [") != std::string::npos && l.find(" s left") != std::string::npos;
    });
    if (drawn && lines.size() <= static_cast<size_t>(rows)) {
      seen.screens.push_back(screen);
      const auto w = words_of(screen);
      seen.words.insert(w.begin(), w.end());
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  tmux.keys("q");
  return seen;
}

// At 80×24, 100×40 and 200×50, and resized from 100×40 to 80×24 mid-step: the status line and
// the time left are on every capture of the step screen, and no word is cut (every word seen
// at a narrow size is one the 200-column screens show whole).
TEST(WizardTmux, TheStepScreenFitsEveryTerminalAndAResizeMidStep) {
  testing::TempDir dir;
  const StepScreens wide = watch_first_step(dir, "wide", 200, 50);
  ASSERT_FALSE(wide.screens.empty());
  for (const auto& [name, size, resize] :
       {std::tuple{"small", std::pair{80, 24}, std::optional<std::pair<int, int>>{}},
        std::tuple{"medium", std::pair{100, 40}, std::optional<std::pair<int, int>>{}},
        std::tuple{"resized", std::pair{100, 40},
                   std::optional<std::pair<int, int>>{std::pair{80, 24}}}}) {
    const StepScreens seen = watch_first_step(dir, name, size.first, size.second, resize);
    ASSERT_FALSE(seen.screens.empty()) << name;
    for (const std::string& screen : seen.screens) {
      EXPECT_NE(screen.find(" s left"), std::string::npos) << name << ":\n" << screen;
      EXPECT_NE(screen.find("a: abort the step"), std::string::npos) << name << ":\n" << screen;
    }
    // The scroll hint appears only where the screen is taller than the terminal.
    for (const std::string& word : seen.words)
      EXPECT_TRUE(wide.words.count(word) || word == "PgUp" || word == "PgDn" || word == "more")
          << name << ": '" << word << "' cut or unknown";
  }
}

TEST(WizardTmux, CtrlCRestoresTheTerminal) {
  testing::TempDir dir;
  const std::string script = dir / "run.sh";
  // The shell ignores the interrupt (it would end the script); the wizard handles it.
  testing::write_text(script, "trap '' INT\nstty -g > " + dir / "before" + "\n" + GYROCAL_BINARY +
                                  " wizard --source sim,realtime=1,speed=2 --session " + dir / "s" +
                                  "\necho $? > " + dir / "exit_code" + "\nstty -g > " +
                                  dir / "after" + "\nsleep 60\n");
  Tmux tmux("sh " + script);
  ASSERT_FALSE(tmux.wait_for("Enter: begin", 10).empty());
  tmux.keys("Enter");
  ASSERT_FALSE(tmux.wait_for("Enter: start").empty());
  tmux.keys("Enter");
  ASSERT_FALSE(tmux.wait_for("averaging [").empty());
  tmux.keys("C-c");
  ASSERT_TRUE(wait_for_file(dir / "after"));
  EXPECT_EQ(testing::read_text(dir / "before"), testing::read_text(dir / "after"));
  EXPECT_EQ(testing::read_text(dir / "exit_code"), "130\n");  // 128 + SIGINT
  EXPECT_NE(tmux.screen().find("wizard interrupted"), std::string::npos) << tmux.screen();
}

}  // namespace
}  // namespace gyrocal
