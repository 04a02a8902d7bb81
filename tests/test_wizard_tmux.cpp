// The wizard on a real terminal: the binary in a tmux session, driven by keys, read back from
// the screen.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <thread>

#include "test_support.hpp"

namespace gyrocal {
namespace {

class Tmux {
 public:
  explicit Tmux(const std::string& command)
      : socket_("gyrocal-test-" + std::to_string(::getpid())) {
    testing::run_command("tmux -L " + socket_ + " new-session -d -x 120 -y 60 '" + command + "'");
  }
  ~Tmux() { testing::run_command("tmux -L " + socket_ + " kill-server"); }
  std::string screen() const {
    return testing::run_command("tmux -L " + socket_ + " capture-pane -p").out;
  }
  void keys(const std::string& keys) const {
    testing::run_command("tmux -L " + socket_ + " send-keys " + keys);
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
  std::string socket_;
};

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
  for (int step = 2; step <= 9; ++step) {
    ASSERT_FALSE(tmux.wait_for("step " + std::to_string(step) + "/9").empty()) << tmux.screen();
    ASSERT_FALSE(tmux.wait_for("Enter: start").empty()) << tmux.screen();
    tmux.keys("Enter");
  }
  ASSERT_FALSE(tmux.wait_for("gyrocal fit: plan 'default'").empty()) << tmux.screen();
  tmux.keys("e");
  ASSERT_FALSE(tmux.wait_for("gyro_cal.h").empty()) << tmux.screen();
  tmux.keys("q");
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (!std::filesystem::exists(dir / "exit_code") && std::chrono::steady_clock::now() < end)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(testing::read_text(dir / "exit_code"), "0\n");
  const auto j = nlohmann::json::parse(testing::read_text(session + "/session.json"));
  for (const auto& step : j["steps"]) EXPECT_EQ(step["status"], "done") << step["id"];
  EXPECT_TRUE(std::filesystem::exists(session + "/gyro_cal.h"));
}

}  // namespace
}  // namespace gyrocal
