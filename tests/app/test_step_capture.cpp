// The step-capture object that `run` and the wizard both drive: its phases and live view, and
// what commit and abort do to a session.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <filesystem>

#include "app/procedure/procedure.hpp"
#include "core/model/geometry.hpp"
#include "io/sources/sim_config.hpp"
#include "tests/support/test_support.hpp"

namespace gyrocal {
namespace {

ino_t inode(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 ? st.st_ino : 0;
}

bool has_part_files(const std::string& session_dir) {
  for (const auto& e : std::filesystem::directory_iterator(session_dir + "/steps"))
    if (e.path().extension() == ".part") return true;
  return false;
}

// The step begins with the platter stopped for the accelerometer's static window, then the
// operator starts it, then it settles: each phase says what it waits for, in that order.
TEST(StepCapture, ReportsSettlingWithItsReasonThenAveragingThenDone) {
  testing::TempDir dir;
  // The platter slowed 5 % by the placement and recovering over 4 s: nothing counts at first.
  auto procedure = Procedure::open({dir / "s", std::nullopt, "sim,transient_s=4", std::nullopt});
  ASSERT_TRUE(procedure.ok()) << procedure.error().message;
  auto capture = procedure->begin_capture(0);
  ASSERT_TRUE(capture.ok()) << capture.error().message;
  bool saw_settling = false, saw_averaging = false;
  // The reasons while settling, in the order they came, each once.
  std::vector<std::string> reasons;
  const std::vector<std::string> expected = {"keep the platter stopped",
                                             "the platter is stopped: start it",
                                             "waiting for the platter to settle"};
  for (int polls = 0; polls < 10000; ++polls) {
    auto ended = capture->poll(25);  // half a second at 50 Hz
    ASSERT_TRUE(ended.ok());
    if (*ended) break;
    const StepProgress p = capture->progress(true);
    EXPECT_EQ(p.duration_s, 20);
    if (p.phase == CapturePhase::kSettling) {
      saw_settling = true;
      EXPECT_FALSE(saw_averaging) << "settling after averaging began";
      std::string kind;
      for (const std::string& e : expected)
        if (p.waiting.rfind(e, 0) == 0) kind = e;
      ASSERT_FALSE(kind.empty()) << p.waiting;
      if (reasons.empty() || reasons.back() != kind) reasons.push_back(kind);
    } else {
      ASSERT_EQ(p.phase, CapturePhase::kAveraging);
      saw_averaging = true;
      EXPECT_TRUE(p.waiting.empty());
      ASSERT_TRUE(p.capture && p.checks);
    }
  }
  EXPECT_TRUE(saw_settling);
  EXPECT_TRUE(saw_averaging);
  EXPECT_EQ(reasons, expected);
  EXPECT_TRUE(capture->finished());
  EXPECT_EQ(capture->progress(false).phase, CapturePhase::kDone);
  auto record = capture->result();
  ASSERT_TRUE(record.ok()) << record.error().message;
  EXPECT_GT(record->checks->settled_after_s, 1.0);
  // The static window: the stopped seconds less the margin before the platter turned, gravity
  // read through the simulator's accelerometer.
  const SimConfig sim;
  ASSERT_TRUE(record->static_window);
  const StaticWindow& w = *record->static_window;
  // The spin-up's first 5 % of the rate takes 0.05 s of its 1 s.
  EXPECT_NEAR(w.duration_s,
              procedure->plan().turntable.static_window_s + sim.start_delay_s +
                  StaticWindowCollector::kTurningFraction * sim.spin_up_s -
                  StaticWindowCollector::kSpinUpMarginS,
              0.05);
  const Eigen::Vector3d gravity =
      accel_reading(sim.accel_truth, up_axis(procedure->plan().steps[0]));
  // Within the placement's tilt (0.1°, 1.7 mg, per direction) at 3.5 σ.
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(w.accel_mean_g[a], gravity[a], 0.006);
  // Only the counted samples go to the magnetometer's readings for its fit.
  EXPECT_GE(record->mag_readings.size(), MagTrace::kCapacity / 2);
  capture->abort();
}

TEST(StepCapture, TheLiveViewJudgesByTheFinalReference) {
  // With a magnetometer the final record's rate is the magnetometer's: so is the live one's,
  // so that the screen never shows a pass that the record then fails.
  testing::TempDir dir;
  auto procedure = Procedure::open({dir / "s", std::nullopt, "sim", std::nullopt});
  ASSERT_TRUE(procedure.ok());
  auto capture = procedure->begin_capture(0);
  ASSERT_TRUE(capture.ok());
  std::optional<ReferenceRate> live;
  while (!*capture->poll(50)) {
    const StepProgress p = capture->progress(true);
    if (p.elapsed_s > 10 && p.reference) live = p.reference;
  }
  ASSERT_TRUE(live.has_value());
  const auto record = capture->result();
  ASSERT_TRUE(record.ok());
  EXPECT_EQ(live->source, RateSource::kMagnetometer);
  EXPECT_EQ(record->reference.source, RateSource::kMagnetometer);
  EXPECT_NEAR(live->rate_about_up_dps, record->reference.rate_about_up_dps, 0.05);
  capture->abort();
}

TEST(StepCapture, ARedoKeepsTheOldCaptureUntilCommittedAndAnAbortLeavesNothing) {
  testing::TempDir dir;
  const std::string s = dir / "s";
  {
    auto procedure = Procedure::open({s, std::nullopt, "sim", std::nullopt});
    ASSERT_TRUE(procedure.ok());
    for (size_t i : procedure->steps_to_capture()) ASSERT_TRUE(procedure->capture(i).ok());
  }
  const std::string raw = s + "/steps/x-z-0.csv";
  const std::string session_before = testing::read_text(s + "/session.json");
  const ino_t raw_before = inode(raw);
  ASSERT_NE(raw_before, 0u);

  auto procedure = Procedure::open({s, std::nullopt, std::nullopt, std::nullopt});
  ASSERT_TRUE(procedure.ok());
  ASSERT_TRUE(procedure->redo("x-z-0").ok());
  EXPECT_EQ(procedure->steps_to_capture(), std::vector<size_t>{0});
  // Aborted half way: the session, its record and raw file are as they were.
  {
    auto capture = procedure->begin_capture(0);
    ASSERT_TRUE(capture.ok());
    for (int i = 0; i < 10; ++i) ASSERT_TRUE(capture->poll(50).ok());
    EXPECT_TRUE(has_part_files(s));
    capture->abort();
  }
  EXPECT_FALSE(has_part_files(s));
  EXPECT_EQ(testing::read_text(s + "/session.json"), session_before);
  EXPECT_EQ(inode(raw), raw_before);
  // Captured to the end but not committed: still the old one.
  auto capture = procedure->begin_capture(0);
  ASSERT_TRUE(capture.ok());
  while (!*capture->poll()) {
  }
  EXPECT_EQ(testing::read_text(s + "/session.json"), session_before);
  EXPECT_EQ(inode(raw), raw_before);
  EXPECT_EQ(procedure->steps_done(), default_plan().steps.size());
  // Committed: the new capture replaces it, and the step is no longer to be redone.
  auto record = procedure->commit(0, *capture);
  ASSERT_TRUE(record.ok()) << record.error().message;
  EXPECT_NE(inode(raw), raw_before);
  EXPECT_FALSE(has_part_files(s));
  EXPECT_TRUE(procedure->steps_to_capture().empty());
}

// A replayed log that grows between being measured and being kept (a logger still writing
// it) is refused by name: the session would otherwise keep other samples than it measured.
TEST(StepCapture, AReplayedLogThatChangesBeforeItIsKeptIsRefused) {
  testing::TempDir dir;
  {
    auto sim = Procedure::open({dir / "a", std::nullopt, "sim", std::nullopt});
    ASSERT_TRUE(sim.ok()) << sim.error().message;
    for (size_t i = 0; i < sim->plan().steps.size(); ++i) ASSERT_TRUE(sim->capture(i).ok());
  }
  auto replay =
      Procedure::open({dir / "b", std::nullopt, "replay:" + dir / "a/steps", std::nullopt});
  ASSERT_TRUE(replay.ok()) << replay.error().message;
  ASSERT_TRUE(replay->capture(0).ok());
  EXPECT_EQ(replay->session().data().steps[0].raw_kept, KeptAs::kHardLink);
  const std::string log = dir / "a/steps/" + replay->plan().steps[1].id + ".csv";
  testing::write_text(log, testing::read_text(log) + "99,1,2,3,0,0,1,0,0,0,25\n");
  auto kept = replay->capture(1);
  ASSERT_FALSE(kept.ok());
  EXPECT_NE(kept.error().message.find(log + " changed while gyrocal read it"), std::string::npos)
      << kept.error().message;
  EXPECT_EQ(replay->session().data().steps[1].status, StepStatus::kPending);
  EXPECT_FALSE(std::filesystem::exists(dir / "b/steps/" + replay->plan().steps[1].id + ".csv"));
}

// The recorded steps are measured on several threads, but the error is the first in plan
// order, as if they were read one by one, and nothing is written.
TEST(StepCapture, AReplayWithTwoBadLogsNamesTheFirstInPlanOrder) {
  testing::TempDir dir;
  {
    auto sim = Procedure::open({dir / "a", std::nullopt, "sim", std::nullopt});
    ASSERT_TRUE(sim.ok()) << sim.error().message;
    for (size_t i = 0; i < sim->plan().steps.size(); ++i) ASSERT_TRUE(sim->capture(i).ok());
  }
  const Plan plan = default_plan();
  for (const size_t bad : {size_t{6}, size_t{2}}) {
    const std::string log = dir / "a/steps/" + plan.steps[bad].id + ".csv";
    std::string text = testing::read_text(log);
    text.replace(text.find('\n', text.size() / 2) + 1, 1, "x");
    testing::write_text(log, text);
  }
  for (int attempt = 0; attempt < 5; ++attempt) {
    auto replay =
        Procedure::open({dir / "b", std::nullopt, "replay:" + dir / "a/steps", std::nullopt});
    ASSERT_FALSE(replay.ok());
    EXPECT_NE(replay.error().message.find(plan.steps[2].id + ".csv:"), std::string::npos)
        << replay.error().message;
    EXPECT_FALSE(std::filesystem::exists(dir / "b"));
  }
}

}  // namespace
}  // namespace gyrocal
