// The calibration history's database: entries read back as written; a history of an older
// gyrocal migrated with its rows; another program's database, a file that is not a database, a
// damaged one and a newer gyrocal's refused, each unchanged; several processes writing at once,
// every entry kept.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "io/history/history_db.hpp"
#include "tests/support/test_support.hpp"

namespace gyrocal {
namespace {

using testing::TempDir;

HistoryEntry entry(const std::string& device, int n) {
  HistoryEntry e;
  e.device = device;
  e.at_utc = fmt::format("2026-12-{:02d}T10:00:00Z", 1 + n % 28);
  e.kind = n % 2 ? "export" : "run";
  e.format = n % 2 ? "px4" : "";
  e.session = "/benches/s" + std::to_string(n);
  e.source = "hid:16c0:0486:ABC";
  e.plan = "default";
  e.gyrocal_version = "test";
  e.trustworthy = true;
  e.sensors_trusted = {"gyro", "accel"};
  e.parameters = {{"gyro", "bias bx", "°/s", 0.1 + n, 0.009},
                  {"gyro", "gain kx", "", 1.0001, 1e-5},
                  {"accel", "bias bz", "g", -0.02, 1e-4}};
  return e;
}

std::string bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

void run_sql(const std::string& path, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
  char* message = nullptr;
  EXPECT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &message), SQLITE_OK)
      << (message ? message : "");
  sqlite3_free(message);
  sqlite3_close(db);
}

TEST(HistoryDb, EntriesReadBackAsWritten) {
  TempDir dir;
  const std::string path = dir / "deep/er/history.sqlite";
  EXPECT_FALSE(HistoryDb::open(path, false).ok());  // none yet: an error that says so
  auto db = HistoryDb::open(path, true);
  ASSERT_TRUE(db.ok()) << db.error().message;
  EXPECT_EQ(db->opened_version(), 0);
  for (int n = 0; n < 3; ++n) ASSERT_TRUE(db->add(entry("imu-a", n)).ok());
  ASSERT_TRUE(db->add(entry("imu-b", 7)).ok());
  auto a = db->entries("imu-a");
  ASSERT_TRUE(a.ok());
  ASSERT_EQ(a->size(), 3u);
  const HistoryEntry& e = (*a)[1];
  EXPECT_EQ(e.kind, "export");
  EXPECT_EQ(e.format, "px4");
  EXPECT_EQ(e.sensors_trusted, (std::vector<std::string>{"gyro", "accel"}));
  ASSERT_EQ(e.parameters.size(), 3u);
  EXPECT_EQ(e.parameters[0].name, "bias bx");
  EXPECT_EQ(e.parameters[0].unit, "°/s");
  EXPECT_DOUBLE_EQ(e.parameters[0].value, 1.1);
  EXPECT_DOUBLE_EQ(e.parameters[0].std, 0.009);
  auto devices = db->devices();
  ASSERT_TRUE(devices.ok());
  ASSERT_EQ(devices->size(), 2u);
  EXPECT_EQ((*devices)[0].device, "imu-a");
  EXPECT_EQ((*devices)[0].calibrations, 3);
  // Reopened: gyrocal's, at the current schema, in WAL.
  auto again = HistoryDb::open(path, false);
  ASSERT_TRUE(again.ok()) << again.error().message;
  EXPECT_EQ(again->opened_version(), HistoryDb::kSchemaVersion);
  EXPECT_EQ(again->entries("imu-b")->size(), 1u);
}

// A history written by the first gyrocal that kept one (schema 1): migrated on opening, its
// rows kept with the new columns' defaults, new entries added beside them.
TEST(HistoryDb, AnOlderGyrocalsHistoryIsMigrated) {
  TempDir dir;
  const std::string path = dir / "old.sqlite";
  run_sql(path, std::string(history_migrations().at(0)) +
                    fmt::format("PRAGMA application_id = {}; PRAGMA user_version = 1;",
                                HistoryDb::kApplicationId) +
                    "INSERT INTO calibrations (device, at_utc, kind, session, source, trustworthy)"
                    " VALUES ('imu-a', '2026-11-02T09:00:00Z', 'run', '/s0', 'sim', 1);"
                    "INSERT INTO parameters VALUES (1, 'gyro', 'bias bx', 0.1, 0.006);");
  auto db = HistoryDb::open(path, true);
  ASSERT_TRUE(db.ok()) << db.error().message;
  EXPECT_EQ(db->opened_version(), 1);
  ASSERT_TRUE(db->add(entry("imu-a", 5)).ok());
  auto entries = db->entries("imu-a");
  ASSERT_TRUE(entries.ok()) << entries.error().message;
  ASSERT_EQ(entries->size(), 2u);
  EXPECT_EQ((*entries)[0].at_utc, "2026-11-02T09:00:00Z");
  EXPECT_EQ((*entries)[0].format, "");
  EXPECT_EQ((*entries)[0].parameters.at(0).unit, "");
  EXPECT_DOUBLE_EQ((*entries)[0].parameters.at(0).value, 0.1);
  EXPECT_EQ(HistoryDb::open(path, false)->opened_version(), HistoryDb::kSchemaVersion);
}

// Refused, each file left as it was: another program's database, a file that is not one, a
// damaged history, a newer gyrocal's.
TEST(HistoryDb, AFileThatIsNotThisHistoryIsRefusedUnchanged) {
  TempDir dir;
  const std::string foreign = dir / "foreign.sqlite";
  run_sql(foreign, "CREATE TABLE bags (name TEXT); INSERT INTO bags VALUES ('x');");
  const std::string text = dir / "notes.sqlite";
  testing::write_text(text, std::string(4096, 'x') + "this is not a database\n");
  const std::string damaged = dir / "damaged.sqlite";
  {
    auto db = HistoryDb::open(damaged, true);
    ASSERT_TRUE(db.ok());
    for (int n = 0; n < 20; ++n) ASSERT_TRUE(db->add(entry("imu", n)).ok());
  }
  {
    // Checkpointed into the file, then its schema page overwritten past its header.
    run_sql(damaged, "PRAGMA wal_checkpoint(TRUNCATE); PRAGMA journal_mode = DELETE;");
    std::string bytes = bytes_of(damaged);
    for (size_t i = 100; i < 400 && i < bytes.size(); ++i) bytes[i] = static_cast<char>(0xA5);
    testing::write_text(damaged, bytes);
  }
  const std::string newer = dir / "newer.sqlite";
  {
    ASSERT_TRUE(HistoryDb::open(newer, true).ok());
    run_sql(newer, "PRAGMA user_version = 99;");
  }
  struct Case {
    std::string path, says;
  };
  for (const Case& c :
       {Case{foreign, "another program's SQLite database"}, Case{text, "not an SQLite database"},
        Case{damaged, "damaged"}, Case{newer, "a newer gyrocal"}}) {
    const std::string before = bytes_of(c.path);
    auto db = HistoryDb::open(c.path, true);
    ASSERT_FALSE(db.ok()) << c.path;
    EXPECT_NE(db.error().message.find(c.says), std::string::npos) << db.error().message;
    EXPECT_NE(db.error().message.find(c.path), std::string::npos) << db.error().message;
    EXPECT_EQ(bytes_of(c.path), before) << c.path;
    EXPECT_FALSE(std::filesystem::exists(c.path + "-wal")) << c.path;
  }
}

// Four benches adding fifty calibrations each at once, every one through its own connection in
// its own process: all two hundred kept, none lost to a lock.
TEST(HistoryDb, SeveralProcessesWriteAtOnce) {
  TempDir dir;
  const std::string path = dir / "shared.sqlite";
  constexpr int kWriters = 4, kEach = 50;
  std::vector<pid_t> children;
  for (int w = 0; w < kWriters; ++w) {
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      auto db = HistoryDb::open(path, true);  // every one may be the first
      int failures = db.ok() ? 0 : 100;
      for (int n = 0; n < kEach && db.ok(); ++n)
        failures += !db->add(entry("bench-" + std::to_string(w), n)).ok();
      _exit(failures);
    }
    children.push_back(pid);
  }
  for (const pid_t pid : children) {
    int status = 0;
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 0);
  }
  auto db = HistoryDb::open(path, false);
  ASSERT_TRUE(db.ok());
  auto devices = db->devices();
  ASSERT_EQ(devices->size(), static_cast<size_t>(kWriters));
  for (const HistoryDevice& d : *devices) EXPECT_EQ(d.calibrations, kEach);
  EXPECT_EQ(db->entries("bench-2")->at(7).parameters.size(), 3u);
}

TEST(HistoryDb, TheDefaultPathFollowsXdgAndHome) {
  const char* xdg = std::getenv("XDG_DATA_HOME");
  const std::string saved = xdg ? xdg : "";
  setenv("XDG_DATA_HOME", "/data/home", 1);
  EXPECT_EQ(default_history_path(), "/data/home/gyrocal/history.sqlite");
  unsetenv("XDG_DATA_HOME");
  const char* home = std::getenv("HOME");
  const std::string saved_home = home ? home : "";
  setenv("HOME", "/home/op", 1);
  EXPECT_EQ(default_history_path(), "/home/op/.local/share/gyrocal/history.sqlite");
  unsetenv("HOME");
  std::string why;
  EXPECT_EQ(default_history_path(&why), "");
  EXPECT_NE(why.find("HOME"), std::string::npos);
  if (!saved_home.empty()) setenv("HOME", saved_home.c_str(), 1);
  if (!saved.empty()) setenv("XDG_DATA_HOME", saved.c_str(), 1);
}

}  // namespace
}  // namespace gyrocal
