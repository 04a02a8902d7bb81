// The calibration history through the binary: trustworthy runs and every export recorded under
// the device, `gyrocal history` listing them with each parameter's change and whether it moved
// (a different unit under the same name moves; the same unit again does not); --no-history;
// and the history's troubles (no home, a home that cannot hold it, another program's database,
// a source that names no device) costing only the history, with a note.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sqlite3.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "app/exit/exit_code.hpp"
#include "tests/support/cli_support.hpp"
#include "tests/support/test_support.hpp"

namespace gyrocal {
namespace {

using nlohmann::json;
using testing::gyrocal;
using testing::run_command;
using testing::TempDir;

json history_json(const std::string& history, const std::string& device) {
  const auto h = gyrocal("history " + device + " --history " + history + " --json");
  EXPECT_EQ(h.exit_code, 0) << h.err;
  return json::parse(h.out);
}

TEST(HistoryCli, RunsAndExportsAreRecordedAndCompared) {
  TempDir dir;
  const std::string h = dir / "history.sqlite";
  for (int seed : {1, 2}) {
    const auto run = gyrocal(fmt::format("run --source sim,seed={} --session {} --history {}", seed,
                                         dir / ("s" + std::to_string(seed)), h));
    ASSERT_EQ(run.exit_code, 0) << run.err;
    EXPECT_NE(run.err.find("gyrocal: note: history: calibration #" + std::to_string(seed) +
                           " of sim recorded in " + h),
              std::string::npos)
        << run.err;
  }
  // The same simulated unit twice, its noise drawn anew: nothing moved.
  json doc = history_json(h, "sim");
  ASSERT_EQ(doc["calibrations"].size(), 2u);
  const json& second = doc["calibrations"][1];
  EXPECT_EQ(second["kind"], "run");
  EXPECT_EQ(second["sensors_trusted"], (json{"gyro", "accel", "mag"}));
  EXPECT_EQ(second["change"]["since_id"], 1);
  EXPECT_EQ(second["change"]["parameters"].size(), 31u);  // 12 gyro, 9 accel, 10 mag
  EXPECT_EQ(second["change"]["moved"], 0) << second["change"].dump(1);
  for (const json& p : second["change"]["parameters"]) {
    const double z = p["delta"].get<double>() / p["std"].get<double>();
    EXPECT_NEAR(p["z"].get<double>(), z, 1e-9);
    EXPECT_LT(std::abs(z), second["change"]["threshold_z"].get<double>());
  }
  // An export is recorded too, with its format.
  const auto exported =
      gyrocal("export --session " + dir / "s2" + " --format ardupilot --history " + h);
  ASSERT_EQ(exported.exit_code, 0) << exported.err;
  doc = history_json(h, "sim");
  ASSERT_EQ(doc["calibrations"].size(), 3u);
  EXPECT_EQ(doc["calibrations"][2]["kind"], "export");
  EXPECT_EQ(doc["calibrations"][2]["format"], "ardupilot");
  // --no-history: nothing.
  ASSERT_EQ(
      gyrocal("export --session " + dir / "s2" + " --history " + h + " --no-history").exit_code, 0);
  EXPECT_EQ(history_json(h, "sim")["calibrations"].size(), 3u);
  // The text: the device's calibrations, and the last one's changes since the one before.
  const auto text = gyrocal("history sim --history " + h);
  ASSERT_EQ(text.exit_code, 0);
  EXPECT_NE(text.out.find("sim: 3 calibration(s)"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("#3 since #2"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("gyro bias bx "), std::string::npos) << text.out;
  const auto list = gyrocal("history --history " + h);
  EXPECT_NE(list.out.find("sim  3 calibration(s)"), std::string::npos) << list.out;
  // The report shows it.
  ASSERT_EQ(gyrocal("report --session " + dir / "s2" + " --history " + h + " -o " + dir / "r.html")
                .exit_code,
            0);
  const std::string html = testing::read_text(dir / "r.html");
  EXPECT_NE(html.find("<h2 id=\"history\">History of sim</h2>"), std::string::npos);
  EXPECT_NE(html.find("history: gyro bias"), std::string::npos);
}

// Two different units under one name (a repaired board, a swapped sensor): their biases moved.
TEST(HistoryCli, ADifferentUnitUnderTheSameNameMoved) {
  TempDir dir;
  const std::string h = dir / "history.sqlite";
  for (int seed : {3, 4})
    ASSERT_EQ(gyrocal(fmt::format("run --source sim,imu=mongoose,seed={} --session {} "
                                  "--history {} --device bench-imu",
                                  seed, dir / ("s" + std::to_string(seed)), h))
                  .exit_code,
              0);
  const json doc = history_json(h, "bench-imu");
  ASSERT_EQ(doc["calibrations"].size(), 2u);
  const json& change = doc["calibrations"][1]["change"];
  EXPECT_GT(change["moved"].get<int>(), 3) << change.dump(1);
  bool bias_moved = false;
  for (const json& p : change["parameters"])
    bias_moved = bias_moved || (p["name"] == "bias bx" && p["moved"].get<bool>());
  EXPECT_TRUE(bias_moved);
  const auto text = gyrocal("history bench-imu --history " + h);
  EXPECT_NE(text.out.find(": moved"), std::string::npos) << text.out;
}

// Nothing else needs the history: each of its troubles leaves the run's outcome as it was and
// says why nothing was recorded.
TEST(HistoryCli, TheHistorysTroublesCostOnlyTheHistory) {
  TempDir dir;
  const std::string bin = GYROCAL_BINARY;
  // No home at all.
  auto r = run_command("env -u HOME -u XDG_DATA_HOME " + bin + " run --session " + dir / "a");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("history not recorded: no home directory"), std::string::npos) << r.err;
  // A home that cannot hold it: a file where its folder would go.
  testing::write_text(dir / "home-file", "x");
  r = run_command("env -u XDG_DATA_HOME HOME=" + dir / "home-file" + " " + bin + " run --session " +
                  dir / "b");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("history not recorded"), std::string::npos) << r.err;
  // Another program's database, named: refused, untouched, the run as it was.
  const std::string foreign = dir / "other.sqlite";
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(foreign.c_str(), &db), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(db, "CREATE TABLE t (x); INSERT INTO t VALUES (1);", nullptr, nullptr,
                           nullptr),
              SQLITE_OK);
    sqlite3_close(db);
  }
  const std::string before = testing::read_text(foreign);
  r = gyrocal("run --session " + dir / "c" + " --history " + foreign);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("another program's SQLite database"), std::string::npos) << r.err;
  EXPECT_EQ(testing::read_text(foreign), before);
  const auto shown = gyrocal("history --history " + foreign + " --json");
  EXPECT_EQ(shown.exit_code, kExitBadInput);
  EXPECT_EQ(json::parse(shown.out)["error"]["code"], "bad_input");
  // A history of its own: listed, and a device it does not hold named with those it does.
  r = gyrocal("export --session " + dir / "c" + " --history " + dir / "h.sqlite");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(gyrocal("history --history " + dir / "h.sqlite").exit_code, 0);
  const auto missing = gyrocal("history nobody --history " + dir / "h.sqlite");
  EXPECT_EQ(missing.exit_code, kExitBadInput);
  EXPECT_NE(missing.err.find("no calibration of device 'nobody'; its devices: sim"),
            std::string::npos)
      << missing.err;
  const auto none = gyrocal("history --history " + dir / "none.sqlite");
  EXPECT_EQ(none.exit_code, kExitBadInput);
  EXPECT_NE(none.err.find(dir / "none.sqlite"), std::string::npos);
}

// A log names no device: its calibration is recorded under --device, and without it a note says
// how.
TEST(HistoryCli, ASourceThatNamesNoDeviceNeedsDevice) {
  TempDir dir;
  const auto rec = gyrocal("record --source sim -o " + dir / "bench.mcap");
  ASSERT_EQ(rec.exit_code, 0) << rec.err;
  const auto run = gyrocal("run --source log:" + dir / "bench.mcap" + " --session " + dir / "s" +
                           " --history " + dir / "h.sqlite");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_NE(run.err.find("does not say which device it is; name it with --device NAME"),
            std::string::npos)
      << run.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "h.sqlite"));
  const auto named = gyrocal("export --session " + dir / "s" + " --history " + dir / "h.sqlite" +
                             " --device lab-imu-7");
  ASSERT_EQ(named.exit_code, 0) << named.err;
  EXPECT_EQ(history_json(dir / "h.sqlite", "lab-imu-7")["calibrations"].size(), 1u);
}

}  // namespace
}  // namespace gyrocal
