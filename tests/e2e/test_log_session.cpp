// End to end: one recording of the whole bench. `record` writes the simulated bench as one
// ROS 2 MCAP, steps and handling; `run --source log:FILE` finds the plan's steps in it and
// fits what the same bench run live fits; a recording that does not match the plan is refused
// saying which step and where, and `--segments` sets the steps by hand.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "app/exit/exit_code.hpp"
#include "io/formats/plan_file.hpp"
#include "tests/support/cli_support.hpp"
#include "tests/support/fit_json.hpp"
#include "tests/support/test_support.hpp"

namespace gyrocal {
namespace {

using nlohmann::json;
using testing::gyrocal;
using testing::TempDir;

// The default plan with its steps changed by `edit`, as a file.
std::string plan_file(const TempDir& dir, const std::string& name,
                      const std::function<void(Plan&)>& edit) {
  Plan plan = default_plan();
  edit(plan);
  const std::string path = dir / (name + ".toml");
  testing::write_text(path, plan_to_toml(plan));
  return path;
}

TEST(LogSession, AWholeBenchInOneMcapFitsAsTheLiveBenchDoes) {
  TempDir dir;
  for (int seed : {2, 3}) {
    const std::string spec = "sim,seed=" + std::to_string(seed);
    const std::string log = dir / ("bench" + std::to_string(seed) + ".mcap");
    const auto rec = gyrocal("record --source " + spec + " -o " + log);
    ASSERT_EQ(rec.exit_code, 0) << rec.err;
    EXPECT_NE(rec.err.find("wrote " + log), std::string::npos) << rec.err;
    const auto from_log = gyrocal("run --source log:" + log + " --session " +
                                  dir / ("l" + std::to_string(seed)) + " --json");
    ASSERT_EQ(from_log.exit_code, 0) << from_log.err;
    // The table of what was found, and each step's place in the recording.
    EXPECT_NE(from_log.err.find("the plan's 13 steps found in the recording"), std::string::npos)
        << from_log.err;
    EXPECT_NE(from_log.err.find("static window of step x-z-0"), std::string::npos);
    EXPECT_NE(from_log.err.find("step flip-z: note: from the recording's"), std::string::npos);
    const json fit = json::parse(from_log.out);
    EXPECT_EQ(fit["verdict"]["status"], "trustworthy");
    testing::expect_truth_within_4_sigma(fit, "from the log, seed " + std::to_string(seed));
    // The turning is the live bench's samples, each step's edges a window apart at most: the
    // same gains and angles, within their standard errors. (The static windows are a second
    // longer, the cube set down before the step: they measure the biases anew.)
    const auto live = gyrocal("run --source " + spec + " --session " +
                              dir / ("s" + std::to_string(seed)) + " --json");
    ASSERT_EQ(live.exit_code, 0) << live.err;
    const json live_fit = json::parse(live.out);
    const ParamVector d = (testing::theta_of(fit) - testing::theta_of(live_fit))
                              .cwiseQuotient(testing::theta_of(live_fit, "std"));
    EXPECT_LT(d.head<9>().cwiseAbs().maxCoeff(), 1.5) << d.transpose();
    EXPECT_TRUE(fit["accelerometer"]["verdict"]["trustworthy"].get<bool>());
    EXPECT_TRUE(fit["magnetometer"]["verdict"]["trustworthy"].get<bool>());
    // The report says where each step's samples were found.
    if (seed == 2) {
      const auto report = gyrocal("report --session " + dir / "l2" + " -o " + dir / "r.html");
      EXPECT_EQ(report.exit_code, 0) << report.err;
      const std::string html = testing::read_text(dir / "r.html");
      EXPECT_NE(html.find("id=\"source-notes\""), std::string::npos);
      EXPECT_NE(html.find("z-y-45: from the recording's"), std::string::npos);
    }
  }
}

TEST(LogSession, TheTemperatureOnItsOwnTopicGivesTheBiasItsTemperatureModel) {
  TempDir dir;
  // 20 °C an hour over the 17-minute bench: the fit models b(T) (beyond fit.temp_range_c).
  const std::string spec = "sim,seed=3,temp_rate_c_per_h=20";
  ASSERT_EQ(gyrocal("record --source " + spec + " -o " + dir / "ramp.mcap").exit_code, 0);
  const auto from_log =
      gyrocal("run --source log:" + dir / "ramp.mcap" + " --session " + dir / "l" + " --json");
  const auto live = gyrocal("run --source " + spec + " --session " + dir / "s" + " --json");
  ASSERT_EQ(from_log.exit_code, 0) << from_log.err;
  ASSERT_EQ(live.exit_code, 0) << live.err;
  const json a = json::parse(from_log.out)["temperature"], b = json::parse(live.out)["temperature"];
  ASSERT_FALSE(a.is_null());
  ASSERT_FALSE(b.is_null());
  EXPECT_NEAR(a["reference_c"].get<double>(), b["reference_c"].get<double>(), 0.01);
  for (int i = 0; i < 3; ++i)
    EXPECT_LT(std::abs(a["bias_slope_dps_per_c"][i].get<double>() -
                       b["bias_slope_dps_per_c"][i].get<double>()),
              1.5 * b["bias_slope_std_dps_per_c"][i].get<double>())
        << i;
}

TEST(LogSession, ARecordingThatDoesNotMatchThePlanIsRefusedSayingWhich) {
  TempDir dir;
  struct Case {
    std::string name;
    std::function<void(Plan&)> edit;
    std::string says;
  };
  const std::vector<Case> cases = {
      {"missing", [](Plan& p) { p.steps.erase(p.steps.begin() + 4); },
       "step y-x-30 (y up, 30° toward +x, turning) is not in the recording"},
      {"swapped", [](Plan& p) { std::swap(p.steps[1], p.steps[6]); },
       "step x-z-30 (x up, 30° toward +z) is at "},
      {"short", [](Plan& p) { p.steps[7].duration_s = 12; }, "step z-y-30 is too short: 1"},
      {"extra",
       [](Plan& p) {
         Step again = p.steps[0];
         again.id = "again";
         p.steps.insert(p.steps.begin() + 5, again);
       },
       "which no step of the plan takes there"},
  };
  for (const Case& c : cases) {
    const std::string log = dir / (c.name + ".mcap");
    ASSERT_EQ(gyrocal("record --source sim,seed=4 --plan " + plan_file(dir, c.name, c.edit) +
                      " -o " + log)
                  .exit_code,
              0);
    const auto r =
        gyrocal("run --source log:" + log + " --session " + dir / ("s-" + c.name) + " --json");
    EXPECT_EQ(r.exit_code, kExitBadInput) << c.name << ": " << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << c.name << ": " << r.err;
    EXPECT_NE(r.err.find("--segments FILE"), std::string::npos) << c.name;
    // Nothing was captured: the session was never made.
    EXPECT_FALSE(std::filesystem::exists(dir / ("s-" + c.name))) << c.name;
    const json doc = json::parse(r.out);
    EXPECT_EQ(doc["error"]["code"], "bad_input") << c.name;
  }
}

TEST(LogSession, SegmentsSetByHandTakeTheStepsAsTheySay) {
  TempDir dir;
  const std::string log = dir / "short.mcap";
  ASSERT_EQ(
      gyrocal("record --source sim,seed=4 --plan " +
              plan_file(dir, "short", [](Plan& p) { p.steps[7].duration_s = 12; }) + " -o " + log)
          .exit_code,
      0);
  const auto refused = gyrocal("run --source log:" + log + " --session " + dir / "s");
  ASSERT_EQ(refused.exit_code, kExitBadInput);
  // The refusal ends with the steps it matched, as a segments file: kept, the steps are taken.
  const size_t at = refused.err.find("step,start_s,end_s");
  ASSERT_NE(at, std::string::npos) << refused.err;
  const std::string segments = dir / "segments.csv";
  testing::write_text(segments, refused.err.substr(at));
  const auto r = gyrocal("run --source log:" + log + " --segments " + segments + " --session " +
                         dir / "s" + " --json");
  ASSERT_TRUE(r.exit_code == 0 || r.exit_code == kExitUntrustworthy) << r.err;
  EXPECT_NE(r.err.find("step z-y-30: note: from the recording's"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("as " + segments + " sets it"), std::string::npos);
  EXPECT_EQ(json::parse(r.out)["steps"].size(), 13u);
  // A segments file that leaves a step out, or names one the plan lacks: which, and where.
  testing::write_text(segments, "step,start_s,end_s\nx-z-0,0,24\nnope,30,40\n");
  auto bad =
      gyrocal("run --source log:" + log + " --segments " + segments + " --session " + dir / "t");
  EXPECT_EQ(bad.exit_code, kExitBadInput);
  EXPECT_NE(bad.err.find("step nope is not in plan 'default'"), std::string::npos) << bad.err;
  testing::write_text(segments, "step,start_s,end_s\nx-z-0,0,x24\n");
  bad = gyrocal("run --source log:" + log + " --segments " + segments + " --session " + dir / "t");
  EXPECT_NE(bad.err.find("segments.csv line 2: 'x24' is not a number of seconds"),
            std::string::npos)
      << bad.err;
  bad = gyrocal("run --source sim --segments " + segments + " --session " + dir / "t");
  EXPECT_EQ(bad.exit_code, kExitBadInput);
  EXPECT_NE(bad.err.find("goes with --source log:FILE"), std::string::npos);
}

TEST(LogSession, RecordTurnsALogIntoCsvWholeOrAStepOfIt) {
  TempDir dir;
  const std::string log = dir / "bench.mcap";
  ASSERT_EQ(gyrocal("record --source sim,seed=5 -o " + log).exit_code, 0);
  // Whole: the MCAP's samples as the CSV of the same bench.
  const auto whole = gyrocal("record --source log:" + log + " -o " + dir / "whole.csv");
  ASSERT_EQ(whole.exit_code, 0) << whole.err;
  ASSERT_EQ(gyrocal("record --source sim,seed=5 -o " + dir / "direct.csv").exit_code, 0);
  const std::string a = testing::read_text(dir / "whole.csv"),
                    b = testing::read_text(dir / "direct.csv");
  EXPECT_EQ(std::count(a.begin(), a.end(), '\n'), std::count(b.begin(), b.end(), '\n'));
  // The same columns, the temperature from its own topic.
  EXPECT_EQ(a.substr(0, a.find('\n')), "t,gx,gy,gz,ax,ay,az,mx,my,mz,temp");
  EXPECT_EQ(b.substr(0, b.find('\n')), a.substr(0, a.find('\n')));
  // One step: the part of the recording it was found in.
  const auto step = gyrocal("record --source log:" + log + " --step z-y-45 -o " + dir / "z.csv");
  ASSERT_EQ(step.exit_code, 0) << step.err;
  EXPECT_NE(step.err.find("note: from the recording's"), std::string::npos) << step.err;
  const auto noise_list = gyrocal("noise " + log + " --list --json");
  ASSERT_EQ(noise_list.exit_code, 0);
  EXPECT_EQ(json::parse(noise_list.out)["topics"].size(), 3u);  // IMU, field, temperature
  // An unknown format, and a log that is not one.
  EXPECT_EQ(gyrocal("record --source sim --format ulog -o " + dir / "x").exit_code, kExitBadInput);
  testing::write_text(dir / "not.bag", "hello");
  const auto not_log = gyrocal("run --source log:" + dir / "not.bag" + " --session " + dir / "n");
  EXPECT_EQ(not_log.exit_code, kExitBadInput);
  EXPECT_NE(not_log.err.find("is not a log this gyrocal reads"), std::string::npos);
}

TEST(LogSession, AReplayTakesAStepsLogWhereItsCsvWouldBeAndTheReportReadsTheSession) {
  TempDir dir;
  const Plan plan = default_plan();
  // Half the steps as ROS 2 MCAPs, half as CSV: one replay directory.
  for (size_t i = 0; i < plan.steps.size(); ++i) {
    const std::string& id = plan.steps[i].id;
    const std::string file = dir / ("steps/" + id + (i % 2 ? ".mcap" : ".csv"));
    ASSERT_EQ(gyrocal("record --source sim,seed=7 --step " + id + " -o " + file).exit_code, 0);
  }
  const auto r =
      gyrocal("run --source replay:" + dir / "steps" + " --session " + dir / "s" + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json fit = json::parse(r.out);
  EXPECT_EQ(fit["verdict"]["status"], "trustworthy");
  testing::expect_truth_within_4_sigma(fit, "a replay of logs");
  // The session keeps gyrocal's CSV of every step, a log's written anew.
  EXPECT_EQ(testing::read_text(dir / "s/steps/x-z-30.csv").substr(0, 10), "t,gx,gy,gz");
  const auto report = gyrocal("report --session " + dir / "s" + " -o " + dir / "r.html");
  EXPECT_EQ(report.exit_code, 0) << report.err;
  EXPECT_GT(std::filesystem::file_size(dir / "r.html"), 10000u);
  // A step with neither: the message names what the directory has.
  std::filesystem::remove(dir / "steps/x-z-30.mcap");
  const auto missing = gyrocal("run --source replay:" + dir / "steps" + " --session " + dir / "t");
  EXPECT_EQ(missing.exit_code, kExitBadInput);
  EXPECT_NE(missing.err.find("x-z-30.csv: not found"), std::string::npos) << missing.err;
  EXPECT_NE(missing.err.find("or a log <step-id>.mcap"), std::string::npos);
}

}  // namespace
}  // namespace gyrocal
