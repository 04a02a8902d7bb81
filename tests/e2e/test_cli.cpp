// End to end: the real binary, on the simulated bench and on replayed files.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <algorithm>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <thread>

#include "app/exit/exit_code.hpp"
#include "core/model/model.hpp"
#include "io/files/content_hash.hpp"
#include "io/formats/plan_file.hpp"
#include "io/sources/sim_config.hpp"
#include "tests/support/cli_support.hpp"
#include "tests/support/fit_bench.hpp"
#include "tests/support/fit_json.hpp"
#include "tests/support/smoke_set.hpp"
#include "tests/support/test_support.hpp"

namespace gyrocal {
namespace {

using nlohmann::json;
using testing::run_command;
using testing::TempDir;

using testing::gyrocal;

using testing::expect_truth_within_4_sigma;
using testing::theta_of;

std::string flipped_plan_file(const TempDir& dir, double duration_s = 20) {
  Plan plan = default_plan();
  plan.name = "flipped";
  for (size_t i = 0, n = plan.steps.size(); i < n; ++i) {
    Step s = plan.steps[i];
    s.id = "flip-" + s.id;
    s.principal.sign = -1;
    plan.steps.push_back(s);
  }
  for (Step& s : plan.steps) s.duration_s = duration_s;
  const std::string path = dir / "flipped.toml";
  testing::write_text(path, plan_to_toml(plan));
  return path;
}

TEST(Cli, RunRecoversTheSimulatedTruthOverSeeds) {
  for (int seed = 1; seed <= testing::runs_for_build(4, 1); ++seed) {
    TempDir dir;
    const auto r = gyrocal("run --source sim,seed=" + std::to_string(seed) + " --session " +
                           dir / "s" + " --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json fit = json::parse(r.out);
    expect_truth_within_4_sigma(fit, "seed " + std::to_string(seed));
    EXPECT_EQ(fit["steps"].size(), default_plan().steps.size());
    EXPECT_EQ(fit["verdict"]["status"], "trustworthy");
    for (const char* group : {"gain", "alpha", "bias"})
      EXPECT_TRUE(fit["verdict"]["precision"][group]["ok"].get<bool>()) << group;
    EXPECT_EQ(fit["steps"][0]["rpm_source"], "magnetometer");
    EXPECT_NEAR(fit["steps"][0]["reference_rpm"].get<double>(), 33.333 * 1.003, 0.02);
    EXPECT_TRUE(fit["validation_rms_dps"].is_null());
    EXPECT_TRUE(fit["suspect_steps"].empty());
  }
}

TEST(Cli, FlippedPlanRecoversTheTruthAndPinsTheBias) {
  TempDir dir;
  for (int seed : {5, 6}) {
    std::string session = "s";  // appended, not concatenated: GCC 12's -Wrestrict misfires
    session += std::to_string(seed);
    const auto r = gyrocal("run --source sim,seed=" + std::to_string(seed) + " --plan " +
                           flipped_plan_file(dir) + " --session " + dir / session + " --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json fit = json::parse(r.out);
    expect_truth_within_4_sigma(fit, "flipped seed " + std::to_string(seed));
    EXPECT_LT(fit["std"]["bias_dps"][0].get<double>(), 0.02);
  }
}

TEST(Cli, WithoutMagnetometerTheNominalRpmIsUsedAndItsUncertaintyCarried) {
  TempDir dir;
  const auto r = gyrocal("run --source sim,mag=0 --session " + dir / "s" + " --json");
  // The turntable runs 0.3 % fast: the gains absorb it, within the 0.5 % rpm uncertainty, which
  // is beyond the gains' tolerance (0.2 %): not trustworthy, and the reason says what limits it.
  ASSERT_EQ(r.exit_code, kExitUntrustworthy) << r.err;
  const json fit = json::parse(r.out);
  EXPECT_EQ(fit["steps"][0]["rpm_source"], "nominal");
  expect_truth_within_4_sigma(fit, "nominal rpm");
  EXPECT_GT(fit["std"]["gain"][0].get<double>(), 0.004);
  EXPECT_TRUE(fit["verdict"]["consistent"].get<bool>());
  EXPECT_FALSE(fit["verdict"]["precision"]["gain"]["ok"].get<bool>());
  EXPECT_TRUE(fit["verdict"]["precision"]["bias"]["ok"].get<bool>());
  EXPECT_NE(fit["verdict"]["reasons"].dump().find("rpm uncertainty"), std::string::npos)
      << fit["verdict"]["reasons"];
  const auto op =
      gyrocal("run --source sim,mag=0 --rpm 33.433 --session " + dir / "op" + " --json");
  ASSERT_EQ(op.exit_code, kExitUntrustworthy) << op.err;
  EXPECT_EQ(json::parse(op.out)["steps"][0]["rpm_source"], "operator");
}

TEST(Cli, AWrongWedgeIsNamedAndTheFitIsNotTrusted) {
  TempDir dir;
  const auto r = gyrocal("run --source sim,tilt.x-z-45=40 --session " + dir / "s" + " --json");
  EXPECT_EQ(r.exit_code, 3) << r.err;
  const json fit = json::parse(r.out);
  ASSERT_EQ(fit["suspect_steps"].size(), 1u) << fit["suspect_steps"];
  EXPECT_EQ(fit["suspect_steps"][0], "x-z-45");
  EXPECT_FALSE(fit["trustworthy"].get<bool>());
}

TEST(Cli, NloptAndHuberPathsRun) {
  TempDir dir;
  const auto linear = gyrocal("run --source sim --session " + dir / "s" + " --json");
  const auto nlopt = gyrocal("fit --session " + dir / "s" + " --method nlopt --json");
  ASSERT_EQ(nlopt.exit_code, 0) << nlopt.err;
  const ParamVector a = theta_of(json::parse(linear.out)), b = theta_of(json::parse(nlopt.out));
  EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 1e-7);
  const auto huber = gyrocal("fit --session " + dir / "s" + " --method nlopt --loss huber --json");
  ASSERT_EQ(huber.exit_code, 0) << huber.err;
  EXPECT_EQ(json::parse(huber.out)["loss"], "huber");
  EXPECT_EQ(gyrocal("fit --session " + dir / "s" + " --loss huber").exit_code, 2);
}

TEST(Cli, KillDuringRunThenRerunGivesTheSameResult) {
  TempDir dir;
  const std::string plan = flipped_plan_file(dir, 5);
  const auto unbroken =
      gyrocal("run --source sim,seed=8 --plan " + plan + " --session " + dir / "a" + " --json");
  ASSERT_EQ(unbroken.exit_code, 0) << unbroken.err;

  for (int attempt = 0; attempt < 2; ++attempt) {
    const std::string session = dir / ("b" + std::to_string(attempt));
    const pid_t pid = ::fork();
    if (pid == 0) {
      const std::string out = session + ".log";
      ::freopen(out.c_str(), "w", stdout);
      ::freopen("/dev/null", "w", stderr);
      const std::string source = "sim,seed=8,realtime=1,speed=20";
      ::execl(GYROCAL_BINARY, GYROCAL_BINARY, "run", "--source", source.c_str(), "--plan",
              plan.c_str(), "--session", session.c_str(), static_cast<char*>(nullptr));
      ::_exit(127);
    }
    // 18 steps of 5 s at 20× real time (0.25 s each): killed as soon as the session has
    // stored 2 (or 11) steps, during the next one, however loaded the machine is.
    const int stored_before_kill = attempt == 0 ? 2 : 11;
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(120);
    while (std::chrono::steady_clock::now() < give_up) {
      int stored = 0;
      try {
        const json j = json::parse(testing::read_text(session + "/session.json"));
        for (const auto& s : j["steps"]) stored += s["status"] == "done";
      } catch (const json::exception&) {
        // not written yet
      }
      if (stored >= stored_before_kill) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    ::kill(pid, SIGKILL);
    int status = 0;
    ::waitpid(pid, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status))
        << "exit " << WEXITSTATUS(status) << ": " << testing::read_text(session + ".log");
    const json partial = json::parse(testing::read_text(session + "/session.json"));
    int done = 0;
    for (const auto& s : partial["steps"]) done += s["status"] == "done";
    EXPECT_GT(done, 0);
    EXPECT_LT(done, 18);

    const auto resumed = gyrocal("run --session " + session + " --json");
    ASSERT_EQ(resumed.exit_code, unbroken.exit_code) << resumed.err;
    const json a = json::parse(unbroken.out), b = json::parse(resumed.out);
    EXPECT_EQ(theta_of(a), theta_of(b));
    EXPECT_EQ(theta_of(a, "std"), theta_of(b, "std"));
    for (const auto& s : b["steps"]) EXPECT_EQ(s["status"], "done");
    for (const auto& e : std::filesystem::directory_iterator(session + "/steps"))
      EXPECT_NE(e.path().extension(), ".part") << e.path();
  }
}

// Ctrl-C in the middle of a 20 s step stops the run at once (not at the step's end), discards
// the step, keeps the session, exits 130 and, with --json, still prints one document.
TEST(Cli, CtrlCStopsTheStepInProgressAndKeepsTheSession) {
  TempDir dir;
  const std::string session = dir / "s", out = dir / "out.json";
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::freopen(out.c_str(), "w", stdout);
    ::freopen("/dev/null", "w", stderr);
    ::execl(GYROCAL_BINARY, GYROCAL_BINARY, "run", "--source", "sim,realtime=1", "--session",
            session.c_str(), "--json", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // The first step is being captured once its raw file is being written.
  const std::string part = session + "/steps/x-z-0.csv.part";
  const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!std::filesystem::exists(part) && std::chrono::steady_clock::now() < give_up)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ASSERT_TRUE(std::filesystem::exists(part));
  const auto sent = std::chrono::steady_clock::now();
  ::kill(pid, SIGINT);
  int status = 0;
  ::waitpid(pid, &status, 0);
  const double waited_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - sent).count();
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 128 + SIGINT);
  EXPECT_LT(waited_s, 10) << "it waited for the step to end";
  const json reply = json::parse(testing::read_text(out));
  EXPECT_EQ(reply["error"]["code"], "interrupted");
  EXPECT_NE(reply["error"]["message"].get<std::string>().find("resumes"), std::string::npos);
  const json stored = json::parse(testing::read_text(session + "/session.json"));
  EXPECT_EQ(stored["steps"][0]["status"], "pending");
  EXPECT_FALSE(std::filesystem::exists(part));
}

// A session directory from elsewhere is data: a raw_file outside it (absolute, with .., or a
// symbolic link that leads out) and an unknown name in session.json are refused by name, and
// nothing of the outside file is read or quoted.
TEST(Cli, ASessionFromElsewhereCannotLeadOutsideItself) {
  TempDir dir;
  ASSERT_EQ(gyrocal("run --source sim,seed=4 --session " + dir / "a").exit_code, 0);
  const std::string original = testing::read_text(dir / "a/session.json");
  testing::write_text(dir / "secret.txt", "top secret line\n");
  auto edited = [&](const std::function<void(json&)>& edit) {
    json j = json::parse(original);
    edit(j);
    testing::write_text(dir / "a/session.json", j.dump());
  };
  const std::vector<std::pair<std::string, std::function<void(json&)>>> cases = {
      {"is not a path inside the session",
       [&](json& j) { j["steps"][0]["raw_file"] = dir / "secret.txt"; }},
      {"is not a path inside the session",
       [&](json& j) { j["steps"][0]["raw_file"] = "steps/../../secret.txt"; }},
      {"step status 'dun' is not one of done, failed, pending",
       [&](json& j) { j["steps"][1]["status"] = "dun"; }},
      {"raw_kept 'symlink' is not one of", [&](json& j) { j["steps"][1]["raw_kept"] = "symlink"; }},
      {"check status 'ok' is not one of",
       [&](json& j) { j["steps"][2]["checks"]["rpm"]["status"] = "ok"; }},
      {"reference source 'guess' is not one of",
       [&](json& j) { j["steps"][2]["reference"]["source"] = "guess"; }},
  };
  for (const auto& [expected, edit] : cases) {
    edited(edit);
    for (const std::string& command :
         std::vector<std::string>{"report -o " + dir / "r.html", "fit", "export"}) {
      const auto r = gyrocal(command + " --session " + dir / "a");
      EXPECT_EQ(r.exit_code, 2) << command << ": " << r.err;
      EXPECT_NE(r.err.find(expected), std::string::npos) << command << ": " << r.err;
      EXPECT_EQ(r.err.find("top secret"), std::string::npos) << r.err;
    }
  }
  // A symbolic link in place of a step's log, leading out.
  testing::write_text(dir / "a/session.json", original);
  const std::string raw = dir / "a/steps/x-z-0.csv";
  std::filesystem::remove(raw);
  std::filesystem::create_symlink(dir / "secret.txt", raw);
  const auto r = gyrocal("report -o " + dir / "r.html --session " + dir / "a");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("outside the session directory (a symbolic link)"), std::string::npos)
      << r.err;
  EXPECT_EQ(r.err.find("top secret"), std::string::npos) << r.err;
}

TEST(Cli, ResumeKeepsThePlanAndSourceAndRedoRecaptures) {
  TempDir dir;
  const std::string s = dir / "s";
  const auto first = gyrocal("run --source sim,seed=3 --session " + s + " --json");
  ASSERT_EQ(first.exit_code, 0);
  const auto again = gyrocal("run --session " + s + " --json");
  ASSERT_EQ(again.exit_code, 0);
  EXPECT_EQ(theta_of(json::parse(first.out)), theta_of(json::parse(again.out)));
  // The redone step is captured again — a new raw file (a new inode, written and renamed) —
  // and no other step is touched; the deterministic sim then gives the same θ.
  auto inode = [&](const std::string& step) {
    struct stat st {};
    ::stat((s + "/steps/" + step + ".csv").c_str(), &st);
    return st.st_ino;
  };
  const auto redone_before = inode("y-x-30"), kept_before = inode("x-z-0");
  ASSERT_NE(redone_before, 0u);
  const auto redo = gyrocal("run --session " + s + " --redo y-x-30 --json");
  ASSERT_EQ(redo.exit_code, 0) << redo.err;
  EXPECT_NE(inode("y-x-30"), redone_before) << "y-x-30 was not captured again";
  EXPECT_EQ(inode("x-z-0"), kept_before) << "a step not redone was rewritten";
  EXPECT_EQ(theta_of(json::parse(first.out)), theta_of(json::parse(redo.out)));

  auto other_source = gyrocal("run --session " + s + " --source sim,seed=4");
  EXPECT_EQ(other_source.exit_code, 2);
  EXPECT_NE(other_source.err.find("resume without --source"), std::string::npos)
      << other_source.err;
  auto other_plan = gyrocal("run --session " + s + " --plan " + flipped_plan_file(dir));
  EXPECT_EQ(other_plan.exit_code, 2);
  EXPECT_NE(other_plan.err.find("resume without --plan"), std::string::npos) << other_plan.err;
  auto bad_redo = gyrocal("run --session " + s + " --redo nope");
  EXPECT_EQ(bad_redo.exit_code, 2);
  EXPECT_NE(bad_redo.err.find("no such step"), std::string::npos);
}

TEST(Cli, ReplayOfASessionReproducesItsFit) {
  TempDir dir;
  const auto sim = gyrocal("run --source sim,seed=2 --session " + dir / "a" + " --json");
  ASSERT_EQ(sim.exit_code, 0);
  const auto replay =
      gyrocal("run --source replay:" + dir / "a/steps" + " --session " + dir / "b" + " --json");
  ASSERT_EQ(replay.exit_code, 0) << replay.err;
  const json a = json::parse(sim.out), b = json::parse(replay.out);
  const ParamVector d = (theta_of(a) - theta_of(b)).cwiseQuotient(theta_of(a, "std"));
  EXPECT_LT(d.cwiseAbs().maxCoeff(), 1e-3);
}

// A log as a flight computer writes a MicroStrain IMU's: nanoseconds since the epoch, rad/s,
// its own column names, and a second packet's rows interleaved with the IMU's fields empty. A
// column map in the replay spec reads it as it comes, and the fit is the session's it was
// written from; the run's notes say how the columns were read.
TEST(Cli, AColumnMapReplaysALogAsItComes) {
  TempDir dir;
  const auto sim = gyrocal("run --source sim,seed=4 --session " + dir / "a" + " --json");
  ASSERT_EQ(sim.exit_code, 0) << sim.err;
  constexpr double kDegPerRad = 180 / std::numbers::pi;
  for (const auto& entry : std::filesystem::directory_iterator(dir / "a/steps")) {
    std::istringstream in(testing::read_text(entry.path().string()));
    std::string line;
    std::getline(in, line);
    ASSERT_EQ(line, "t,gx,gy,gz,ax,ay,az,mx,my,mz,temp");
    std::string out =
        "timestamp,scaledAccelX,scaledAccelY,scaledAccelZ,scaledGyroX,scaledGyroY,scaledGyroZ,"
        "magX,magY,magZ,temperature,estRoll\n";
    while (std::getline(in, line)) {
      std::vector<double> v;
      std::istringstream fields(line);
      for (std::string f; std::getline(fields, f, ',');) v.push_back(std::stod(f));
      ASSERT_EQ(v.size(), 11u);
      const long long ns = 1'700'000'000'000'000'000LL + std::llround(v[0] * 1e9);
      out += fmt::format("{},{},{},{},{:.17g},{:.17g},{:.17g},{},{},{},{},\n", ns, v[4], v[5], v[6],
                         v[1] / kDegPerRad, v[2] / kDegPerRad, v[3] / kDegPerRad, v[7], v[8], v[9],
                         v[10]);
      out += fmt::format("{},,,,,,,,,,,0.5\n", ns + 10'000'000);  // the other packet
    }
    testing::write_text(dir / ("ms/" + entry.path().filename().string()), out);
  }
  const std::string map =
      "t=timestamp:ns;gx=scaledGyroX:rad/s;gy=scaledGyroY:rad/s;gz=scaledGyroZ:rad/s;"
      "ax=scaledAccelX:g;ay=scaledAccelY:g;az=scaledAccelZ:g;mx=magX;my=magY;mz=magZ;"
      "temp=temperature";
  const auto replay = gyrocal("run --source 'replay:" + dir / "ms" + ",columns=" + map +
                              "' --session " + dir / "b" + " --json");
  ASSERT_EQ(replay.exit_code, 0) << replay.err;
  EXPECT_NE(replay.err.find("columns read as t ← timestamp (ns), gx ← scaledGyroX (rad/s)"),
            std::string::npos)
      << replay.err;
  EXPECT_NE(replay.err.find("rows with every column read empty skipped"), std::string::npos);
  const json a = json::parse(sim.out), b = json::parse(replay.out);
  const ParamVector d = (theta_of(a) - theta_of(b)).cwiseQuotient(theta_of(a, "std"));
  EXPECT_LT(d.cwiseAbs().maxCoeff(), 0.01);
  EXPECT_TRUE(b["residual"]["bias_drift"]["modelled"].get<bool>());
  // The map is the session's: a report or a refit reads the kept files with it.
  EXPECT_EQ(gyrocal("report --session " + dir / "b" + " -o " + dir / "b.html").exit_code, 0);
  EXPECT_NE(testing::read_text(dir / "b.html").find("columns=t=timestamp:ns"), std::string::npos);
}

// A logger whose clock ticks more coarsely than it samples: every step's t rounded down to
// 0.07 s from its first stamp (three or four rows a stamp at 50 Hz). The replay fits as the
// exact stamps do, and says how it read them.
TEST(Cli, ReplayOfCoarselyStampedLogsFitsAsTheExactStampsDo) {
  TempDir dir;
  const auto sim = gyrocal("run --source sim,seed=2 --session " + dir / "a" + " --json");
  ASSERT_EQ(sim.exit_code, 0);
  for (const auto& entry : std::filesystem::directory_iterator(dir / "a/steps")) {
    std::istringstream in(testing::read_text(entry.path().string()));
    std::string line, out;
    std::getline(in, line);
    out = line + "\n";
    std::optional<double> t0;
    while (std::getline(in, line)) {
      const size_t comma = line.find(',');
      const double t_exact = std::stod(line.substr(0, comma));
      if (!t0) t0 = t_exact;
      const double t = *t0 + std::floor((t_exact - *t0) / 0.07 + 1e-9) * 0.07;
      out += std::to_string(t) + line.substr(comma) + "\n";
    }
    testing::write_text(dir / ("coarse/" + entry.path().filename().string()), out);
  }
  const auto replay =
      gyrocal("run --source replay:" + dir / "coarse" + " --session " + dir / "b" + " --json");
  ASSERT_EQ(replay.exit_code, 0) << replay.err;
  EXPECT_NE(replay.err.find("rows repeat the time stamp of the row before: the logger's clock "
                            "ticks every 0.07 s"),
            std::string::npos)
      << replay.err;
  const json a = json::parse(sim.out), b = json::parse(replay.out);
  const ParamVector d = (theta_of(a) - theta_of(b)).cwiseQuotient(theta_of(a, "std"));
  // Within a tenth of a standard error: the retimed stamps put the magnetometer's rate a few
  // parts in a million from the exact stamps' (0.07 s ticks over a 24.5 s step).
  EXPECT_LT(d.cwiseAbs().maxCoeff(), 0.1);
  EXPECT_NEAR(b["residual"]["p_value"].get<double>(), a["residual"]["p_value"].get<double>(), 0.05);
}

// A replay keeps each log as a hard link (the same file, nothing written twice) with the hash
// of what it read, which equals the hash the simulator's session wrote; a log changed in place
// since is found on resume and that step alone is captured again; the report says so too.
TEST(Cli, AReplayKeepsItsLogsAsHardLinksAndCapturesAChangedOneAgain) {
  TempDir dir;
  ASSERT_EQ(gyrocal("run --source sim,seed=5 --session " + dir / "a").exit_code, 0);
  const std::string replay = "run --source replay:" + dir / "a/steps" + " --session " + dir / "b";
  const auto first = gyrocal(replay);
  ASSERT_EQ(first.exit_code, 0) << first.err;
  const json a = json::parse(testing::read_text(dir / "a/session.json"));
  const json b = json::parse(testing::read_text(dir / "b/session.json"));
  for (size_t i = 0; i < a["steps"].size(); ++i) {
    const std::string file = a["steps"][i]["raw_file"];
    EXPECT_EQ(a["steps"][i]["raw_kept"], "written");
    EXPECT_EQ(b["steps"][i]["raw_kept"], "hard_link");
    EXPECT_EQ(a["steps"][i]["raw_xxh3"], b["steps"][i]["raw_xxh3"]) << file;
    EXPECT_EQ(a["steps"][i]["raw_xxh3"], hash_hex(*hash_file(dir / "a/" + file))) << file;
    struct stat sa {
    }, sb{};
    ASSERT_EQ(::stat((dir / "a/" + file).c_str(), &sa), 0);
    ASSERT_EQ(::stat((dir / "b/" + file).c_str(), &sb), 0);
    EXPECT_EQ(sa.st_ino, sb.st_ino) << file;
  }

  // The log rewritten in place, one row fewer: the session's link sees it.
  const std::string log = dir / "a/steps/y-x-30.csv";
  std::string text = testing::read_text(log);
  text.resize(text.rfind('\n', text.size() - 2) + 1);
  testing::write_text(log, text);
  const auto resumed = gyrocal("run --session " + dir / "b" + " --json");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_NE(resumed.err.find("step y-x-30: steps/y-x-30.csv no longer holds the samples"),
            std::string::npos)
      << resumed.err;
  EXPECT_NE(resumed.err.find("hard link to the replayed file"), std::string::npos);
  EXPECT_NE(resumed.err.find("captured again"), std::string::npos);
  const json again = json::parse(testing::read_text(dir / "b/session.json"));
  for (size_t i = 0; i < again["steps"].size(); ++i) {
    const bool changed = again["steps"][i]["id"] == "y-x-30";
    EXPECT_EQ(again["steps"][i]["capture"]["n"].get<int>(),
              b["steps"][i]["capture"]["n"].get<int>() - (changed ? 1 : 0));
  }
  EXPECT_NE(again["fit"], nullptr);

  // Changed once more: the report does not plot what the step was not measured from.
  testing::write_text(log, text.substr(0, text.rfind('\n', text.size() - 2) + 1));
  const auto report = gyrocal("report --session " + dir / "b" + " -o " + dir / "r.html");
  EXPECT_EQ(report.exit_code, 1);
  EXPECT_NE(report.err.find("no longer holds the samples"), std::string::npos) << report.err;
  EXPECT_NE(testing::read_text(dir / "r.html").find("no longer holds the samples"),
            std::string::npos);
}

// A replayed log whose logger stopped mid-line: the cut line is left out, the run goes on,
// and the note is printed and kept in the session.
TEST(Cli, ReplayOfALogCutOffMidLineLeavesTheLastLineOutWithANote) {
  TempDir dir;
  ASSERT_EQ(gyrocal("run --source sim,seed=4 --session " + dir / "a").exit_code, 0);
  const std::string path = dir / "a/steps/y-x-30.csv";
  std::string text = testing::read_text(path);
  text.resize(text.size() - 25);  // into the last row, and no newline
  testing::write_text(path, text);
  const auto replay =
      gyrocal("run --source replay:" + dir / "a/steps" + " --session " + dir / "b" + " --json");
  ASSERT_EQ(replay.exit_code, 0) << replay.err;
  // The header, the static window's 3.5 s, the spin-up's 1 s and 20 s of turning at 50 Hz.
  EXPECT_NE(replay.err.find("gyrocal: step y-x-30: note: " + path + ":1226: "), std::string::npos)
      << replay.err;
  EXPECT_NE(replay.err.find("left out (a log cut off mid-line)"), std::string::npos) << replay.err;
  const json original = json::parse(testing::read_text(dir / "a/session.json"));
  const json session = json::parse(testing::read_text(dir / "b/session.json"));
  for (size_t i = 0; i < session["steps"].size(); ++i) {
    const json& step = session["steps"][i];
    const bool cut = step["id"] == "y-x-30";
    EXPECT_EQ(step.contains("source_notes"), cut) << step["id"];
    EXPECT_EQ(step["capture"]["n"].get<int>(),
              original["steps"][i]["capture"]["n"].get<int>() - (cut ? 1 : 0))
        << step["id"];
  }
}

struct Corruption {
  const char* name;
  std::function<std::string(const std::string&)> edit;  // the file's text → the corrupted text
  const char* message;
};

TEST(Cli, BadReplayInputIsRefusedWithFileLineAndColumnAndNothingIsWritten) {
  TempDir dir;
  ASSERT_EQ(
      gyrocal("run --source sim,seed=1,mag=0,accel=0,temp=0 --session " + dir / "a").exit_code,
      kExitUntrustworthy);  // the gains beyond tolerance on the nominal rpm
  auto line_start = [](const std::string& t, int line) {
    size_t p = 0;
    for (int i = 1; i < line; ++i) p = t.find('\n', p) + 1;
    return p;
  };
  const std::vector<Corruption> cases = {
      {"missing-column", [](const std::string& t) { return "t,gx,gy" + t.substr(t.find('\n')); },
       "y-x-30.csv:1: missing column 'gz'"},
      {"not-a-number",
       [&](const std::string& t) {
         std::string s = t;
         const size_t p = line_start(s, 5);
         return s.replace(p, s.find(',', p) - p, "12:30");
       },
       "y-x-30.csv:5: column 't' (field 1): '12:30' is not a finite number"},
      {"nan",
       [&](const std::string& t) {
         std::string s = t;
         const size_t p = s.find(',', line_start(s, 7)) + 1;
         return s.replace(p, s.find(',', p) - p, "NaN");
       },
       "y-x-30.csv:7: column 'gx' (field 2) has no reading (empty or NaN) while the gyro's"},
      {"backwards",
       [&](const std::string& t) {
         std::string s = t;
         const size_t p = line_start(s, 9);
         return s.replace(p, s.find(',', p) - p, "0.01");
       },
       "y-x-30.csv:9: column 't': time goes backwards"},
      {"empty", [](const std::string&) { return std::string(); }, "y-x-30.csv: empty"},
      {"one-row", [&](const std::string& t) { return t.substr(0, line_start(t, 3)); },
       "y-x-30.csv: fewer than two data rows"},
      {"milliseconds",
       [](const std::string& t) {
         std::istringstream lines(t);
         std::string out, line;
         std::getline(lines, line);
         out = line + "\n";
         while (std::getline(lines, line)) {
           const size_t comma = line.find(',');
           out +=
               std::to_string(std::stod(line.substr(0, comma)) * 1000) + line.substr(comma) + "\n";
         }
         return out;
       },
       "y-x-30.csv: the t column puts 1225 samples in 24480 s (0.05 Hz): t must be in seconds"},
  };
  for (const auto& c : cases) {
    const std::string replay = dir / (std::string("replay-") + c.name);
    std::filesystem::copy(dir / "a/steps", replay);
    testing::write_text(replay + "/y-x-30.csv", c.edit(testing::read_text(replay + "/y-x-30.csv")));
    const std::string session = dir / (std::string("s-") + c.name);
    const auto r = gyrocal("run --source replay:" + replay + " --session " + session);
    EXPECT_EQ(r.exit_code, 2) << c.name;
    EXPECT_NE(r.err.find(c.message), std::string::npos) << c.name << ": " << r.err;
    EXPECT_FALSE(std::filesystem::exists(session)) << c.name;
  }
  const std::string missing = dir / "replay-missing";
  std::filesystem::copy(dir / "a/steps", missing);
  std::filesystem::remove(missing + "/z-y-45.csv");
  const auto r = gyrocal("run --source replay:" + missing + " --session " + dir / "s-missing");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("z-y-45.csv: not found"), std::string::npos) << r.err;
  // The message lists what the directory holds instead.
  EXPECT_NE(
      r.err.find("(the directory has flip-x.csv, flip-y.csv, flip-z.csv, static.csv, x-z-0.csv, "),
      std::string::npos)
      << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "s-missing"));
}

// A simulated session's logs copied to DIR/replay and replayed into the session DIR/b, and
// the text of replay/z-y-45.csv with a bad row in its middle.
std::string replayed_session_and_a_bad_log(const TempDir& dir) {
  EXPECT_EQ(
      gyrocal("run --source sim,seed=1,mag=0,accel=0,temp=0 --session " + dir / "a").exit_code,
      kExitUntrustworthy);  // the gains beyond tolerance on the nominal rpm
  std::filesystem::copy(dir / "a/steps", dir / "replay");
  EXPECT_EQ(gyrocal("run --source replay:" + dir / "replay" + " --session " + dir / "b").exit_code,
            kExitUntrustworthy);
  std::string text = testing::read_text(dir / "replay/z-y-45.csv");
  text.insert(text.find('\n', text.size() / 2) + 1, "1,2,x,4\n");
  return text;
}

TEST(Cli, BadReplayInputLeavesAResumedSessionUntouched) {
  TempDir dir;
  const std::string text = replayed_session_and_a_bad_log(dir);
  const std::string replay = dir / "replay", session = dir / "b";
  const std::string before = testing::read_text(session + "/session.json");
  testing::write_text(replay + "/z-y-45.csv", text);
  const auto r = gyrocal("run --session " + session + " --redo x-z-0");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("z-y-45.csv:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("'x' is not a finite number"), std::string::npos) << r.err;
  EXPECT_EQ(testing::read_text(session + "/session.json"), before);
}

// A resumed replay reads only what it captures: a done step's log replaced by another file
// since (the session's link still holds the samples it was measured from) is not read again.
TEST(Cli, AResumedReplayReadsOnlyTheStepsItCaptures) {
  TempDir dir;
  const std::string text = replayed_session_and_a_bad_log(dir);
  const std::string replay = dir / "replay", session = dir / "b";
  const json before = json::parse(testing::read_text(session + "/session.json"));
  testing::write_text(replay + "/new.csv", text);
  std::filesystem::rename(replay + "/new.csv", replay + "/z-y-45.csv");  // a new file
  const auto r = gyrocal("run --session " + session + " --redo x-z-0 --json");
  ASSERT_EQ(r.exit_code, kExitUntrustworthy) << r.err;  // the gains, on the nominal rpm
  const json after = json::parse(testing::read_text(session + "/session.json"));
  EXPECT_EQ(after["steps"][8], before["steps"][8]);                        // z-y-45, untouched
  EXPECT_EQ(after["steps"][0]["capture"], before["steps"][0]["capture"]);  // x-z-0, read again
}

// Without time stamps the steps' times are unknown, so the bias's wander cannot be modelled: the
// replay says so, and fits as the session does with the bias held constant.
TEST(Cli, ReplayWithADeclaredRateNeedsNoTimeColumn) {
  TempDir dir;
  std::string plan = gyrocal("plan show").out;
  const std::string rw = "bias_rw_dps_per_sqrt_s = 0.0002";
  ASSERT_NE(plan.find(rw), std::string::npos) << plan;
  plan.replace(plan.find(rw), rw.size(), "bias_rw_dps_per_sqrt_s = 0");
  const std::string estimate = "estimate_bias_rw = true";
  ASSERT_NE(plan.find(estimate), std::string::npos) << plan;
  plan.replace(plan.find(estimate), estimate.size(), "estimate_bias_rw = false");
  testing::write_text(dir / "constant.toml", plan);
  ASSERT_EQ(gyrocal("run --plan " + dir / "constant.toml" +
                    " --source sim,mag=0,accel=0,temp=0 --session " + dir / "a")
                .exit_code,
            kExitUntrustworthy);  // the gains beyond tolerance on the nominal rpm
  std::filesystem::create_directories(dir / "notime");
  for (const auto& e : std::filesystem::directory_iterator(dir / "a/steps")) {
    std::string text = testing::read_text(e.path().string()), out;
    std::istringstream lines(text);
    for (std::string line; std::getline(lines, line);)
      out += line.substr(line.find(',') + 1) + "\n";
    testing::write_text(dir / ("notime/" + e.path().filename().string()), out);
  }
  EXPECT_EQ(gyrocal("run --source replay:" + dir / "notime" + " --session " + dir / "b").exit_code,
            2);
  const auto held = gyrocal("run --source replay:" + dir / "notime" + ",rate_hz=50 --session " +
                            dir / "held" + " --json");
  ASSERT_EQ(held.exit_code, kExitUntrustworthy) << held.err;
  const json drift = json::parse(held.out)["residual"]["bias_drift"];
  EXPECT_FALSE(drift["modelled"].get<bool>());
  EXPECT_NE(drift["note"].get<std::string>().find("overlap"), std::string::npos) << drift;
  const auto r =
      gyrocal("run --plan " + dir / "constant.toml" + " --source replay:" + dir / "notime" +
              ",rate_hz=50 --session " + dir / "c" + " --json");
  ASSERT_EQ(r.exit_code, kExitUntrustworthy) << r.err;  // the gains, on the nominal rpm
  const auto a = gyrocal("fit --session " + dir / "a" + " --json");
  EXPECT_LT((theta_of(json::parse(a.out)) - theta_of(json::parse(r.out))).cwiseAbs().maxCoeff(),
            1e-6);
}

// The default plan cut to its first three steps (all x up): the gains of y and z, and more,
// are left free.
std::string unidentifiable_plan_file(const TempDir& dir) {
  Plan plan = default_plan();
  plan.steps.resize(3);
  testing::write_text(dir / "p.toml", plan_to_toml(plan));
  return dir / "p.toml";
}

TEST(Cli, AnUnidentifiablePlanIsRefusedNamingTheParameters) {
  TempDir dir;
  const std::string plan = unidentifiable_plan_file(dir);
  const auto r = gyrocal("run --plan " + plan + " --session " + dir / "s");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("cannot identify"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("gain ky"), std::string::npos) << r.err;
}

TEST(Cli, PlanShowPrintsAFileThatRunsAsThePlan) {
  TempDir dir;
  const auto shown = gyrocal("plan show");
  ASSERT_EQ(shown.exit_code, 0);
  testing::write_text(dir / "p.toml", shown.out);
  const auto r = gyrocal("run --plan " + dir / "p.toml" + " --session " + dir / "s" + " --json");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const auto bad = gyrocal("plan show --plan " + dir / "nope.toml");
  EXPECT_EQ(bad.exit_code, 2);
}

TEST(Cli, ExportsJsonAndAHeaderThatCompiles) {
  TempDir dir;
  const auto run = gyrocal("run --session " + dir / "s" + " --json");
  ASSERT_EQ(run.exit_code, 0);
  const auto j = gyrocal("export --session " + dir / "s" + " --format json");
  ASSERT_EQ(j.exit_code, 0);
  EXPECT_EQ(theta_of(json::parse(j.out)), theta_of(json::parse(run.out)));
  const auto h = gyrocal("export --session " + dir / "s" + " --format header -o " + dir / "cal.h");
  ASSERT_EQ(h.exit_code, 0) << h.err;
  // The exported header, compiled and run, applies the session's fit to a reading.
  testing::write_text(dir / "use.c",
                      "#include <stdio.h>\n#include \"cal.h\"\nint main(void) {\n"
                      "  float raw[3] = {-150.5f, 80.25f, 95.0f}, w[3];\n  gyrocal_apply(raw, w);\n"
                      "  printf(\"%.9g %.9g %.9g\\n\", w[0], w[1], w[2]);\n  return 0;\n}\n");
  const auto cc =
      run_command(std::string(GYROCAL_C_COMPILER) + " -std=c99 -Wall -Wextra -Werror -pedantic " +
                  dir / "use.c" + " -o " + dir / "use");
  ASSERT_EQ(cc.exit_code, 0) << cc.err;
  const auto applied = run_command(dir / "use");
  ASSERT_EQ(applied.exit_code, 0);
  std::istringstream got_text(applied.out);
  Eigen::Vector3d got;
  got_text >> got[0] >> got[1] >> got[2];
  const Eigen::Vector3d want =
      calibrate(CalibrationParams::from_vector(theta_of(json::parse(j.out))),
                Eigen::Vector3d(-150.5, 80.25, 95.0));
  EXPECT_LT((got - want).cwiseAbs().maxCoeff(), 1e-4)
      << got.transpose() << " vs " << want.transpose();
  const auto no_fit = gyrocal("export --session " + dir / "none");
  EXPECT_EQ(no_fit.exit_code, 2);
}

// A production fixture must not flash what the verdict refused: `export` of a fit that is not
// trustworthy writes nothing and exits 3; --force writes it, marked as a whole and per group.
TEST(Cli, ExportFollowsTheVerdict) {
  TempDir dir;
  ASSERT_EQ(gyrocal("run --plan seed --session " + dir / "s").exit_code, kExitUntrustworthy);
  const auto refused =
      gyrocal("export --session " + dir / "s" + " --format header -o " + dir / "cal.h");
  EXPECT_EQ(refused.exit_code, kExitUntrustworthy);
  EXPECT_FALSE(std::filesystem::exists(dir / "cal.h"));
  EXPECT_NE(refused.err.find("biases beyond their tolerance"), std::string::npos) << refused.err;
  EXPECT_NE(refused.err.find("--force"), std::string::npos) << refused.err;
  EXPECT_EQ(gyrocal("export --session " + dir / "s").exit_code, kExitUntrustworthy);
  const auto forced =
      gyrocal("export --session " + dir / "s" + " --format header --force -o " + dir / "cal.h");
  ASSERT_EQ(forced.exit_code, 0) << forced.err;
  const std::string header = testing::read_text(dir / "cal.h");
  EXPECT_NE(header.find("#define GYROCAL_TRUSTWORTHY 0"), std::string::npos);
  EXPECT_NE(header.find("#define GYROCAL_BIAS_WITHIN_TOLERANCE 0"), std::string::npos);
  EXPECT_NE(header.find("#define GYROCAL_GAIN_WITHIN_TOLERANCE 1"), std::string::npos);
  EXPECT_NE(header.find("exported anyway: --force"), std::string::npos);
  const auto j = gyrocal("export --session " + dir / "s" + " --force");
  ASSERT_EQ(j.exit_code, 0);
  const json doc = json::parse(j.out);
  EXPECT_FALSE(doc["verdict"]["accepted"].get<bool>());
  EXPECT_FALSE(doc["verdict"]["precision"]["bias"]["ok"].get<bool>());
  EXPECT_GT(doc["verdict"]["precision"]["bias"]["std"].get<double>(),
            doc["verdict"]["precision"]["bias"]["tolerance"].get<double>());
  EXPECT_EQ(doc["verdict"]["precision"]["bias"]["beyond"].size(), 3u);
}

// A plan that accepts a group weak: the fit is trustworthy (exit 0) with a warning, and its
// exports still mark the group beyond tolerance.
TEST(Cli, APlanThatAcceptsTheBiasesWeakIsTrustworthyAndMarksThem) {
  TempDir dir;
  Plan plan = seed_plan();
  plan.fit.accept_weak = {ParamBlock::kBias};
  testing::write_text(dir / "weak.toml", plan_to_toml(plan));
  const auto r = gyrocal("run --plan " + dir / "weak.toml" + " --session " + dir / "s" + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json fit = json::parse(r.out);
  EXPECT_EQ(fit["verdict"]["status"], "trustworthy");
  EXPECT_TRUE(fit["verdict"]["precision"]["bias"]["accepted_weak"].get<bool>());
  EXPECT_NE(fit["verdict"]["warnings"].dump().find("accepted weak by the plan"), std::string::npos)
      << fit["verdict"]["warnings"];
  const auto h = gyrocal("export --session " + dir / "s" + " --format header");
  ASSERT_EQ(h.exit_code, 0) << h.err;
  EXPECT_NE(h.out.find("#define GYROCAL_TRUSTWORTHY 1"), std::string::npos);
  EXPECT_NE(h.out.find("#define GYROCAL_BIAS_WITHIN_TOLERANCE 0"), std::string::npos);
}

// The stored fit is one typed record: read back, it writes the document it was read from; an
// older session's fit is fitted again on request, and a damaged one is named by its key.
TEST(Cli, TheStoredFitReadsBackAsWrittenAndAnOlderOneIsFittedAgain) {
  TempDir dir;
  const auto run = gyrocal("run --session " + dir / "s" + " --json");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto exported = gyrocal("export --session " + dir / "s");
  ASSERT_EQ(exported.exit_code, 0) << exported.err;
  EXPECT_EQ(json::parse(exported.out), json::parse(run.out));
  json doc = json::parse(testing::read_text(dir / "s/session.json"));
  EXPECT_EQ(doc["version"], 2);
  json older = doc;
  older["version"] = 1;
  older["fit"]["verdict"].erase("precision");
  testing::write_text(dir / "s/session.json", older.dump());
  const auto stale = gyrocal("export --session " + dir / "s");
  EXPECT_EQ(stale.exit_code, 2);
  EXPECT_NE(stale.err.find("its fit was stored by an older gyrocal (session version 1"),
            std::string::npos)
      << stale.err;
  EXPECT_NE(stale.err.find("fit --session " + dir / "s" + "` fits its steps again"),
            std::string::npos)
      << stale.err;
  const auto refit = gyrocal("fit --session " + dir / "s" + " --json");
  ASSERT_EQ(refit.exit_code, 0) << refit.err;
  EXPECT_EQ(theta_of(json::parse(refit.out)), theta_of(json::parse(run.out)));
  EXPECT_EQ(json::parse(testing::read_text(dir / "s/session.json"))["version"], 2);
  json singular = doc;
  singular["fit"]["gain"][1] = 0.0;
  testing::write_text(dir / "s/session.json", singular.dump());
  const auto not_invertible = gyrocal("export --session " + dir / "s");
  EXPECT_EQ(not_invertible.exit_code, 2);
  EXPECT_NE(not_invertible.err.find("fit: the gains and angles do not make an invertible model"),
            std::string::npos)
      << not_invertible.err;
  for (const char* key : {"gain", "verdict", "steps"}) {
    json damaged = doc;
    damaged["fit"].erase(key);
    testing::write_text(dir / "s/session.json", damaged.dump());
    const auto r = gyrocal("export --session " + dir / "s" + " --format header");
    EXPECT_EQ(r.exit_code, 2) << key;
    EXPECT_NE(r.err.find(std::string("its stored fit is damaged: fit.") + key + " is missing"),
              std::string::npos)
        << r.err;
  }
}

// run --complete: the seed's plan gets the advisor's step before capturing, the session
// records what was added and why, the fit reaches every tolerance, and a resume keeps it.
TEST(Cli, RunCompleteAddsTheAdvisorsStepsAndTheSessionKeepsThem) {
  TempDir dir;
  const auto r = gyrocal("run --plan seed --complete --session " + dir / "s" + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("--complete: the session's plan now has steps static: add a static step"),
            std::string::npos)
      << r.err;
  const json fit = json::parse(r.out);
  EXPECT_EQ(fit["verdict"]["status"], "trustworthy");
  EXPECT_EQ(fit["steps"].size(), 10u);
  const json session = json::parse(testing::read_text(dir / "s/session.json"));
  ASSERT_EQ(session["plan_extensions"].size(), 1u);
  EXPECT_EQ(session["plan_extensions"][0]["steps"][0], "static");
  EXPECT_NE(session["plan_extensions"][0]["why"].get<std::string>().find("every parameter within"),
            std::string::npos);
  const auto again = gyrocal("run --plan seed --session " + dir / "s");
  EXPECT_EQ(again.exit_code, 0) << again.err;
  const auto other = gyrocal("run --plan default --session " + dir / "s");
  EXPECT_EQ(other.exit_code, 2) << "the session was made with the seed's plan";
  // capture --complete extends a session one step at a time, for a fixture.
  EXPECT_EQ(gyrocal("capture --plan seed --session " + dir / "c" + " --step x-z-0").exit_code, 0);
  const auto added = gyrocal("capture --session " + dir / "c" + " --complete --json");
  ASSERT_EQ(added.exit_code, 0) << added.err;
  EXPECT_EQ(json::parse(added.out)["added_steps"], json::array({"static"}));
  EXPECT_EQ(gyrocal("capture --session " + dir / "c" + " --step static").exit_code, 0);
  // A replay has no samples for a step it was not recorded with.
  const auto replay = gyrocal("run --source replay:" + dir / "s/steps" + " --plan seed --complete" +
                              " --session " + dir / "r");
  EXPECT_EQ(replay.exit_code, 2);
  EXPECT_NE(replay.err.find("cannot be completed on a replay"), std::string::npos) << replay.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "r")) << "refused before the session is made";
}

// The advisor reads what the fit measured: a crooked fixture's estimated placement error, from
// the session's typed stored fit, not the plan's prior.
TEST(Cli, PlanCheckOfASessionPredictsWithTheFitsPlacementError) {
  TempDir dir;
  const auto r = gyrocal("run --source sim,placement_deg=0.4 --session " + dir / "s" + " --json");
  ASSERT_NE(r.out.find("placement_std_deg"), std::string::npos) << r.err;
  const double estimated = json::parse(r.out)["residual"]["placement_std_deg"].get<double>();
  EXPECT_GT(estimated, 0.25);
  const auto check = gyrocal("plan check --session " + dir / "s" + " --json");
  ASSERT_EQ(check.exit_code, 0) << check.err;
  EXPECT_DOUBLE_EQ(json::parse(check.out)["placement_deg"].get<double>(), estimated);
  const auto text = gyrocal("plan check --session " + dir / "s");
  EXPECT_NE(text.out.find("(estimated by the session's fit)"), std::string::npos) << text.out;
}

TEST(Cli, UsageErrorsAndVersion) {
  EXPECT_EQ(gyrocal("run --bogus").exit_code, 2);
  EXPECT_EQ(gyrocal("").exit_code, 2);
  EXPECT_EQ(gyrocal("fit").exit_code, 2);
  const auto v = gyrocal("--version");
  EXPECT_EQ(v.exit_code, 0);
  EXPECT_NE(v.out.find("gyrocal"), std::string::npos);
  EXPECT_EQ(gyrocal("--help").exit_code, 0);
  const auto bad_source = gyrocal("run --source nope --session /tmp/gyrocal-never");
  EXPECT_EQ(bad_source.exit_code, 2);
  EXPECT_NE(bad_source.err.find("unknown kind 'nope'"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists("/tmp/gyrocal-never"));
}

TEST(CliChecks, CleanBenchPassesAndReportsEveryCheck) {
  testing::TempDir dir;
  const auto r = gyrocal("run --session " + dir / "s" + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json fit = json::parse(r.out);
  for (const auto& step : fit["steps"]) {
    const json& c = step["checks"];
    for (const char* key : {"rpm", "oscillation", "resolution", "pose"}) {
      ASSERT_TRUE(c.contains(key)) << key;
      EXPECT_EQ(c[key]["status"], "pass") << step["id"] << " " << key << ": " << c[key]["reason"];
      for (const char* field : {"value", "threshold", "reason"})
        EXPECT_TRUE(c[key].contains(field));
    }
    EXPECT_TRUE(c["oscillation"]["lines"].is_array());
    EXPECT_EQ(c["resolution"]["step_dps"].size(), 3u);
  }
}

struct Fault {
  const char* spec;
  const char* check;
  const char* says;
};

TEST(CliChecks, EachFaultFailsItsCheckAndTheRun) {
  const Fault faults[] = {
      {"sim,touch_at_s=9,touch_pct=3", "rpm", "something touched the platter"},
      {"sim,ripple_dps=3", "oscillation", "45.0 rpm"},
      {"sim,truncate=1", "resolution", "truncates"},
      {"sim,tilt.z-y-30=20", "pose", "the step expects z up, 30° toward +y"},
      {"sim,accel=0,tilt.z-y-30=20", "pose", "the step expects z up, 30° toward +y"},
      {"sim,rpm_error_pct=35", "rpm", "the magnetometer reference says 45.0"},
      {"sim,mag=0,rpm_error_pct=35", "rpm", "the turntable is set to 45 rpm"},
  };
  for (const Fault& f : faults) {
    testing::TempDir dir;
    const auto r =
        gyrocal(std::string("run --source ") + f.spec + " --session " + dir / "s" + " --json");
    EXPECT_EQ(r.exit_code, 3) << f.spec << "\n" << r.err;
    EXPECT_NE(r.err.find(f.says), std::string::npos) << f.spec << "\n" << r.err;
    const json session = json::parse(testing::read_text(dir / "s/session.json"));
    int failed = 0;
    for (const auto& step : session["steps"])
      if (step["status"] == "failed") {
        ++failed;
        EXPECT_EQ(step["checks"][f.check]["status"], "fail") << f.spec;
      }
    EXPECT_GT(failed, 0) << f.spec;
  }
}

TEST(CliTemperature, BiasAgainstTemperatureIsFittedWhenTheStepsSpanEnough) {
  testing::TempDir dir;
  // 60 °C/h over the session's ~25 min and a strong coefficient: b(T) is measurable.
  const std::string spec =
      "sim,seed=4,temp_rate_c_per_h=60,bias_tc_x=0.05,bias_tc_y=-0.03,bias_tc_z=0.02";
  const auto r = gyrocal("run --source " + spec + " --plan " + flipped_plan_file(dir) +
                         " --session " + dir / "s" + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json fit = json::parse(r.out);
  ASSERT_FALSE(fit["temperature"].is_null());
  const double truth[3] = {0.05, -0.03, 0.02};
  for (int a = 0; a < 3; ++a) {
    const double slope = fit["temperature"]["bias_slope_dps_per_c"][a].get<double>();
    const double std = fit["temperature"]["bias_slope_std_dps_per_c"][a].get<double>();
    EXPECT_LT(std::abs(slope - truth[a]), 4 * std) << a;
    EXPECT_LT(std, 0.02) << a;
  }
  const json& t = fit["temperature"];
  EXPECT_GT(t["bias_slope_dps_per_c"][0].get<double>(),
            3 * t["bias_slope_std_dps_per_c"][0].get<double>());
  const auto h = gyrocal("export --session " + dir / "s" + " --format header");
  EXPECT_NE(h.out.find("gyrocal_apply_temp"), std::string::npos);
  // The default bench warms by a fraction of a degree: no temperature term.
  const auto plain = gyrocal("run --session " + dir / "p" + " --json");
  ASSERT_EQ(plain.exit_code, 0);
  EXPECT_TRUE(json::parse(plain.out)["temperature"].is_null());
}

TEST(CliStatic, AStillStepPinsTheBiasAndPutsTheNoiseInTheHeader) {
  testing::TempDir dir;
  testing::write_text(dir / "p.toml", plan_to_toml(testing::seed_plan_with_still_step(300)));
  // A bias that neither walks nor follows the temperature: the still step measures the truth
  // itself, to its own small standard error.
  const auto r = gyrocal("run --source sim,bias_rw=0,bias_tc_x=0,bias_tc_y=0,bias_tc_z=0 --plan " +
                         dir / "p.toml" + " --session " + dir / "s" + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  // Five minutes are a noise record, if a short one: run says so before the first step. The
  // default plan's 20 s static step holds the bias alone and gets no such note.
  EXPECT_NE(r.err.find("noise-model fits (bias instability, rate random walk) usually want 3 h"),
            std::string::npos)
      << r.err;
  const auto plain = gyrocal("run --source sim --session " + dir / "default");
  EXPECT_EQ(plain.exit_code, 0) << plain.err;
  EXPECT_EQ(plain.err.find("noise-model fits"), std::string::npos) << plain.err;
  const json fit = json::parse(r.out);
  expect_truth_within_4_sigma(fit, "with a static step");
  EXPECT_LT(fit["std"]["bias_dps"][0].get<double>(), 0.01);
  const auto h = gyrocal("export --session " + dir / "s" + " --format header");
  ASSERT_EQ(h.exit_code, 0) << h.err;
  EXPECT_NE(h.out.find("Noise (Allan deviation of the static step)"), std::string::npos) << h.out;
  EXPECT_NE(h.out.find("noise density"), std::string::npos);
  // Replayed, the still step's log is a hard link: changed in place afterwards, its noise is
  // not exported as the step's.
  ASSERT_EQ(gyrocal("run --source replay:" + dir / "s/steps" + " --plan " + dir / "p.toml" +
                    " --session " + dir / "r")
                .exit_code,
            0);
  std::string still = testing::read_text(dir / "s/steps/still.csv");
  still.resize(still.rfind('\n', still.size() - 2) + 1);
  testing::write_text(dir / "s/steps/still.csv", still);
  const auto changed = gyrocal("export --session " + dir / "r" + " --format header");
  EXPECT_NE(changed.exit_code, 0);
  EXPECT_NE(changed.err.find("steps/still.csv no longer holds the samples"), std::string::npos)
      << changed.err;
  EXPECT_NE(changed.err.find("--redo still"), std::string::npos) << changed.err;
  const auto report = gyrocal("report --session " + dir / "r" + " -o " + dir / "r.html");
  EXPECT_EQ(report.exit_code, 1);
  EXPECT_NE(report.err.find("gyrocal: report: step still: steps/still.csv no longer holds"),
            std::string::npos)
      << report.err;
  // Without a duration, a static step is the seed's hour.
  auto parsed = parse_plan(
      "[[step]]\nid = \"s\"\nprincipal = \"z\"\nsecondary = \"y\"\nrole = \"static\"\n", "p");
  ASSERT_TRUE(parsed.ok());
  EXPECT_EQ(parsed->steps[0].duration_s, 3600);
}

TEST(CliChecks, ReplayedFaultsFailTheSameChecks) {
  testing::TempDir dir;
  const auto sim = gyrocal("run --source sim,truncate=1,tilt.x-z-45=30 --session " + dir / "a");
  EXPECT_EQ(sim.exit_code, 3);
  const auto replay =
      gyrocal("run --source replay:" + dir / "a/steps" + " --session " + dir / "b" + " --json");
  EXPECT_EQ(replay.exit_code, 3) << replay.err;
  const json a = json::parse(testing::read_text(dir / "a/session.json"));
  const json b = json::parse(testing::read_text(dir / "b/session.json"));
  for (size_t i = 0; i < a["steps"].size(); ++i)
    for (const char* check : {"resolution", "pose"})
      EXPECT_EQ(a["steps"][i]["checks"][check]["status"], b["steps"][i]["checks"][check]["status"])
          << a["steps"][i]["id"] << " " << check;
  EXPECT_NE(replay.err.find("x-z-45: pose fail"), std::string::npos) << replay.err;
  EXPECT_NE(replay.err.find("resolution fail"), std::string::npos);
}

// A gyro as it leaves the factory, its biases 25–38 °/s (the ITG-3200 allows ±40): every check
// passes on a correctly placed cube — the static windows measure the bias — and the fit is
// trustworthy with the biases recovered.
TEST(CliChecks, AFactoryBiasOfTensOfDegreesPerSecondPassesEveryCheck) {
  testing::TempDir dir;
  const auto r = gyrocal("run --source sim,bx=30,by=-25,bz=38 --session " + dir / "s" + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  for (const auto& step : j["steps"]) EXPECT_EQ(step["status"], "done") << step["id"];
  EXPECT_NEAR(j["bias_dps"][0].get<double>(), 30, 0.05);
  EXPECT_NEAR(j["bias_dps"][2].get<double>(), 38, 0.05);
  const json still = j["steps"][9];
  ASSERT_EQ(still["id"], "static");
  EXPECT_NE(still["checks"]["rpm"]["reason"].get<std::string>().find(
                "from the gyro's bias as the static windows measured it"),
            std::string::npos)
      << still["checks"]["rpm"];
}

// The seed's own IMU as it leaves the factory (a Mongoose unit: ITG-3200 offsets up to ±40 °/s,
// ADXL345 offsets of tens of mg, an HMC5883L at 15 Hz beside the 50 Hz gyro, its columns empty
// between readings), captured and replayed from its logs: every check passes both ways, both
// trust it, and the replay reads the magnetometer at its own rate.
TEST(CliChecks, TheSeedsOwnImuAsItLeavesTheFactoryIsCalibratedLiveAndReplayed) {
  testing::TempDir dir;
  const auto live =
      gyrocal("run --source sim,imu=mongoose,seed=2 --session " + dir / "a" + " --json");
  ASSERT_EQ(live.exit_code, 0) << live.err;
  const std::string log = testing::read_text(dir / "a/steps/x-z-0.csv");
  EXPECT_NE(log.find(",,,"), std::string::npos)
      << "the magnetometer's columns empty between readings";
  const auto replay =
      gyrocal("run --source replay:" + dir / "a/steps" + " --session " + dir / "b" + " --json");
  ASSERT_EQ(replay.exit_code, 0) << replay.err;
  EXPECT_NE(replay.err.find("the magnetometer has a reading in"), std::string::npos) << replay.err;
  const json a = json::parse(live.out), b = json::parse(replay.out);
  for (const json* j : {&a, &b}) {
    for (const auto& step : (*j)["steps"]) EXPECT_EQ(step["status"], "done") << step["id"];
    EXPECT_TRUE((*j)["accelerometer"]["verdict"]["trustworthy"].get<bool>());
    EXPECT_TRUE((*j)["magnetometer"]["verdict"]["trustworthy"].get<bool>());
  }
  EXPECT_LT((theta_of(a) - theta_of(b)).cwiseAbs().maxCoeff(), 1e-6);
}

// A cube 2° crooked on its wedge passes the live check (which decides the face and the wedge,
// 15° apart) and is named by the fine check after the fit, with its size and standard error.
TEST(CliChecks, ACrookedCubeIsNamedByTheFinePoseCheck) {
  testing::TempDir dir;
  const auto r = gyrocal("run --source sim,tilt.x-z-30=32 --session " + dir / "s" + " --json");
  EXPECT_EQ(r.exit_code, kExitUntrustworthy) << r.err;
  const json j = json::parse(r.out);
  EXPECT_NE(j["steps"][1]["checks"]["pose"]["status"], "fail");
  // 2° and the step's own random placement (σ_p, 0.1° per direction on the simulator).
  EXPECT_NEAR(j["steps"][1]["pose_error_deg"].get<double>(), 2, 0.35) << j["steps"][1];
  EXPECT_LT(j["steps"][1]["pose_error_std_deg"].get<double>(), 0.05);
  EXPECT_NE(j["verdict"]["reasons"].dump().find("step x-z-30: the platter's axis was 2."),
            std::string::npos)
      << j["verdict"]["reasons"];
}

TEST(CliStatic, UseStaticFalseLeavesTheStillStepOut) {
  testing::TempDir dir;
  Plan plan = testing::seed_plan_with_still_step(60);
  plan.fit.use_static = false;
  testing::write_text(dir / "p.toml", plan_to_toml(plan));
  const auto r = gyrocal("run --plan " + dir / "p.toml" + " --session " + dir / "s" + " --json");
  ASSERT_EQ(r.exit_code, kExitUntrustworthy) << r.err;  // the biases, as without the still step
  const json fit = json::parse(r.out);
  EXPECT_GT(fit["std"]["bias_dps"][0].get<double>(), 0.1);
  EXPECT_EQ(r.err.find("add a static step"), std::string::npos)
      << "a static step would not be fitted: " << r.err;
  EXPECT_EQ(fit["residual"]["dof"], 3 * 9 - 12 - 1);  // σ_p estimated
  EXPECT_TRUE(fit["temperature"].is_null());          // nor does it switch the temperature model on
}

// --json gives a script one document whatever happens: here every step fails its checks.
TEST(CliJson, EveryStepFailedStillPrintsOneDocumentWithTheError) {
  TempDir dir;
  const auto r = gyrocal("run --source sim,truncate=1 --session " + dir / "s" + " --json");
  EXPECT_EQ(r.exit_code, 3) << r.err;
  ASSERT_FALSE(r.out.empty());
  const json j = json::parse(r.out);
  EXPECT_TRUE(j["gain"].is_null());
  EXPECT_TRUE(j["verdict"].is_null());
  ASSERT_TRUE(j["error"].is_object());
  EXPECT_FALSE(j["error"]["message"].get<std::string>().empty());
  EXPECT_EQ(j["error"]["code"], "checks_failed");
  EXPECT_NE(j["error"]["message"].get<std::string>().find("failed its live checks (x-z-0, "),
            std::string::npos)
      << j["error"]["message"];
  EXPECT_EQ(j["steps"].size(), default_plan().steps.size());
  EXPECT_EQ(j["steps"][0]["status"], "failed");
  EXPECT_EQ(j["steps"][0]["checks"]["resolution"]["status"], "fail");
  EXPECT_EQ(j["suspect_steps"].size(), default_plan().steps.size());
}

TEST(CliJson, UnidentifiablePlanAndMissingSessionPrintTheErrorAsJson) {
  TempDir dir;
  const std::string plan = unidentifiable_plan_file(dir);
  const auto r = gyrocal("run --plan " + plan + " --session " + dir / "s --json");
  EXPECT_EQ(r.exit_code, 2);
  const json j = json::parse(r.out);
  EXPECT_EQ(j["error"]["code"], "unidentified");
  // Refused before its first step: nothing captured, no session.
  EXPECT_NE(j["error"]["message"].get<std::string>().find("nothing was captured"),
            std::string::npos)
      << j["error"]["message"];
  EXPECT_FALSE(std::filesystem::exists(dir / "s"));
  const auto f = gyrocal("fit --session " + dir / "nowhere --json");
  EXPECT_EQ(f.exit_code, 2);
  EXPECT_EQ(json::parse(f.out)["error"]["code"], "bad_input");
}

// Bytes from outside that are not UTF-8 — a Latin-1 directory name in the source spec and the
// session — make valid JSON (replaced by U+FFFD), never an abort; later runs work too.
// Every command that takes --json answers with one JSON document on every path: bad input,
// a usage error, a missing file, --help.
TEST(CliJson, EveryCommandAnswersInJsonWhateverFails) {
  TempDir dir;
  testing::write_text(dir / "bad.csv", "t,gx,gy\n0,1,2\n");
  testing::write_text(dir / "plan.toml", "[turntable]\nrpm = -3\n");
  const std::vector<std::pair<std::string, int>> cases = {
      {"noise " + dir / "bad.csv" + " --json", 2},
      {"noise " + dir / "missing.csv" + " --json", 2},
      {"noise " + dir / "bad.csv" + " --json --rate -1", 2},
      {"plan check --plan " + dir / "plan.toml" + " --json", 2},
      {"plan check --json --density x", 2},
      {"capture --session " + dir / "s" + " --step nope --json", 2},
      {"capture --session " + dir / "s2" + " --step x-z-0 --source bogus --json", 2},
      {"run --json --rpm", 2},
      {"fit --json", 2},
      {"fit --json --session " + dir / "none", 2},
      {"devices --json --unknown", 2},
      {"run --json --help", 0},
  };
  for (const auto& [command, code] : cases) {
    const auto r = gyrocal(command);
    EXPECT_EQ(r.exit_code, code) << command << ": " << r.err;
    json j;
    ASSERT_NO_THROW(j = json::parse(r.out)) << command << ": '" << r.out << "'";
    if (code != 0) {
      EXPECT_TRUE(j.at("error").at("code").is_string()) << command;
      EXPECT_FALSE(j.at("error").at("message").get<std::string>().empty()) << command;
      EXPECT_FALSE(r.err.empty()) << command;  // the message, for a person
    }
  }
}

TEST(CliJson, NonUtf8PathsGiveValidJson) {
  TempDir dir;
  ASSERT_EQ(gyrocal("run --source sim,seed=2 --session " + dir / "a").exit_code, 0);
  const std::string latin1 = dir / "medici\xf3n";
  std::filesystem::rename(dir / "a/steps", latin1);
  const std::string session = dir /
                              "s\xe9"
                              "ance";
  for (int run = 0; run < 2; ++run) {
    const auto r =
        gyrocal("run --source 'replay:" + latin1 + "' --session '" + session + "' --json");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const json j = json::parse(r.out);
    EXPECT_NE(j["source"].get<std::string>().find("\xef\xbf\xbd"), std::string::npos);
  }
  EXPECT_NO_THROW(json::parse(testing::read_text(session + "/session.json")));
}

// A replayed file whose cut-off last line holds non-UTF-8 bytes: the note that quotes it is
// valid JSON in the session and the output.
TEST(CliJson, NonUtf8BytesInACutLineGiveValidJson) {
  TempDir dir;
  ASSERT_EQ(gyrocal("run --source sim,seed=2 --session " + dir / "a").exit_code, 0);
  const std::string file = dir / "a/steps/x-z-0.csv";
  std::string text = testing::read_text(file);
  text += "20.0\xff\xfe,1";  // unplugged mid-line, mid-character
  testing::write_text(file, text);
  const auto r =
      gyrocal("run --source replay:" + dir / "a/steps" + " --session " + dir / "b" + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NO_THROW(json::parse(r.out));
  EXPECT_NO_THROW(json::parse(testing::read_text(dir / "b/session.json")));
}

TEST(Cli, PlanCheckPredictsTheStandardErrorsAndNamesTheStepThatFixesAWeakOne) {
  const auto r = gyrocal("plan check --plan seed --density 0.03 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json p = json::parse(r.out);
  EXPECT_GT(p["predicted_std"]["bias_dps"][0].get<double>(), 0.1);
  EXPECT_LT(p["predicted_std"]["alpha_rad"]["yz"].get<double>(), 0.002);
  EXPECT_GT(p["condition_number"].get<double>(), 10);
  const auto& weak = p["weak"];
  EXPECT_NE(std::find(weak.begin(), weak.end(), "bias bx"), weak.end()) << weak;
  bool named = false;
  for (const auto& f : p["fixes"])
    if (f["parameter"] == "bias bx")
      named = f.contains("add_step") && f["std_after"].get<double>() < 0.02;
  EXPECT_TRUE(named) << p["fixes"];
  // A per-sample std at a rate is the same density; a quieter sensor is predicted better.
  const json same = json::parse(gyrocal("plan check --noise 0.3 --rate 100 --json").out);
  EXPECT_NEAR(same["noise_density_dps_per_sqrt_hz"].get<double>(), 0.03, 1e-12);
  const auto refused = gyrocal("plan check --noise 0.3");
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_NE(refused.err.find("--noise DPS needs --rate HZ"), std::string::npos) << refused.err;
}

TEST(Cli, PlanSuggestWritesAPlanThatBeatsTheSeedsForTheSameTime) {
  TempDir dir;
  const auto s = gyrocal("plan suggest --budget 20 --density 0.03");
  ASSERT_EQ(s.exit_code, 0) << s.err;
  EXPECT_NE(s.err.find("biases"), std::string::npos) << s.err;
  testing::write_text(dir / "suggested.toml", s.out);
  const auto check =
      gyrocal("plan check --plan " + dir / "suggested.toml" + " --density 0.03 --json");
  ASSERT_EQ(check.exit_code, 0) << check.err;
  const json p = json::parse(check.out);
  for (int i = 0; i < 3; ++i) EXPECT_LT(p["predicted_std"]["bias_dps"][i].get<double>(), 0.02);
  // The simulator confirms it: a run of the suggested plan pins the biases.
  const auto run =
      gyrocal("run --plan " + dir / "suggested.toml" + " --session " + dir / "s" + " --json");
  ASSERT_NE(run.out.find("bias_dps"), std::string::npos) << run.err;
  const json fit = json::parse(run.out);
  for (int i = 0; i < 3; ++i) EXPECT_LT(fit["std"]["bias_dps"][i].get<double>(), 0.02);
}

// The seed's plan by name: the advisor says before capturing that its biases stay beyond their
// tolerance and what completes it; the fit then is not trustworthy, its reason naming the
// biases, their std, the tolerance and the step to add (exit 3). The default plan reaches them.
TEST(Cli, RunSaysWhatThePlanCannotReachBeforeAndAfter) {
  TempDir dir;
  const auto r = gyrocal("run --plan seed --session " + dir / "s");
  EXPECT_EQ(r.exit_code, kExitUntrustworthy) << r.err;
  EXPECT_NE(r.err.find("gyrocal: note: plan 'seed' predicts bias bx, bias by, bias bz"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("gyrocal: note: to complete the plan: add a static step (20 s"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.out.find("verdict: NOT trustworthy"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("biases beyond their tolerance: bias bx ±"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("> 0.02 °/s (fit.max_bias_std_dps); add a static step (20 s"),
            std::string::npos)
      << r.out;
  const auto by_default = gyrocal("run --session " + dir / "d");
  EXPECT_EQ(by_default.exit_code, 0) << by_default.err;
  EXPECT_EQ(by_default.err.find("predicts bias"), std::string::npos) << by_default.err;
  const auto flipped = gyrocal("run --plan " + flipped_plan_file(dir) + " --session " + dir / "f");
  EXPECT_EQ(flipped.err.find("predicts bias"), std::string::npos) << flipped.err;
}

}  // namespace
}  // namespace gyrocal
