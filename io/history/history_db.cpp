#include "io/history/history_db.hpp"

#include <fmt/format.h>

#include <cstdlib>
#include <filesystem>
#include <memory>

#include "core/base/text.hpp"
#include "io/files/atomic_file.hpp"

namespace gyrocal {

namespace {

struct Finalize {
  void operator()(sqlite3_stmt* s) const { sqlite3_finalize(s); }
};
using Statement = std::unique_ptr<sqlite3_stmt, Finalize>;

// A prepared statement, or none (sqlite3_errmsg says why).
Statement prepared(sqlite3* db, const char* sql) {
  sqlite3_stmt* raw = nullptr;
  if (sqlite3_prepare_v2(db, sql, -1, &raw, nullptr) != SQLITE_OK) return Statement(nullptr);
  return Statement(raw);
}

std::string column_text(sqlite3_stmt* s, int column) {
  const unsigned char* t = sqlite3_column_text(s, column);
  return t ? reinterpret_cast<const char*>(t) : "";
}

std::vector<std::string> split_names(const std::string& text) {
  std::vector<std::string> out;
  size_t at = 0;
  while (at < text.size()) {
    const size_t comma = std::min(text.find(',', at), text.size());
    if (comma > at) out.push_back(text.substr(at, comma - at));
    at = comma + 1;
  }
  return out;
}

}  // namespace

const std::vector<const char*>& history_migrations() {
  static const std::vector<const char*> migrations = {
      // 1: the calibrations and their parameters.
      "CREATE TABLE calibrations ("
      "  id INTEGER PRIMARY KEY,"
      "  device TEXT NOT NULL,"
      "  at_utc TEXT NOT NULL,"
      "  kind TEXT NOT NULL,"
      "  session TEXT NOT NULL,"
      "  source TEXT NOT NULL,"
      "  trustworthy INTEGER NOT NULL);"
      "CREATE TABLE parameters ("
      "  calibration_id INTEGER NOT NULL REFERENCES calibrations(id) ON DELETE CASCADE,"
      "  sensor TEXT NOT NULL,"
      "  name TEXT NOT NULL,"
      "  value REAL NOT NULL,"
      "  std REAL NOT NULL,"
      "  PRIMARY KEY (calibration_id, sensor, name));",
      // 2: what was exported, by which gyrocal, with which plan, which sensors were
      // trustworthy; the parameters' units; a device's calibrations found by an index.
      "ALTER TABLE calibrations ADD COLUMN format TEXT NOT NULL DEFAULT '';"
      "ALTER TABLE calibrations ADD COLUMN plan TEXT NOT NULL DEFAULT '';"
      "ALTER TABLE calibrations ADD COLUMN gyrocal_version TEXT NOT NULL DEFAULT '';"
      "ALTER TABLE calibrations ADD COLUMN sensors_trusted TEXT NOT NULL DEFAULT '';"
      "ALTER TABLE parameters ADD COLUMN unit TEXT NOT NULL DEFAULT '';"
      "CREATE INDEX calibrations_by_device ON calibrations(device, at_utc, id);",
  };
  return migrations;
}

std::string default_history_path(std::string* why) {
  const char* xdg = std::getenv("XDG_DATA_HOME");
  if (xdg && *xdg == '/') return std::string(xdg) + "/gyrocal/history.sqlite";
  const char* home = std::getenv("HOME");
  if (home && *home == '/') return std::string(home) + "/.local/share/gyrocal/history.sqlite";
  if (why) *why = "no home directory (HOME is not set)";
  return {};
}

std::string history_path(const std::string& given, std::string* why) {
  return given.empty() ? default_history_path(why) : given;
}

Result<HistoryDb> HistoryDb::open(const std::string& path, bool create) {
  std::error_code ec;
  if (!create && !std::filesystem::exists(path, ec))
    return bad_input(path +
                     ": no calibration history there (a run that ends trustworthy, or "
                     "an export, starts one)");
  if (create) {
    const std::string dir = std::filesystem::path(path).parent_path().string();
    if (!dir.empty()) GYROCAL_TRY(make_directories(dir));
  }
  sqlite3* raw = nullptr;
  const int flags = SQLITE_OPEN_READWRITE | (create ? SQLITE_OPEN_CREATE : 0) | SQLITE_OPEN_NOMUTEX;
  const int rc = sqlite3_open_v2(path.c_str(), &raw, flags, nullptr);
  HistoryDb db(raw, path);
  if (rc != SQLITE_OK) {
    const std::string why = raw ? sqlite3_errmsg(raw) : sqlite3_errstr(rc);
    const bool denied = rc == SQLITE_CANTOPEN || rc == SQLITE_READONLY || rc == SQLITE_PERM;
    return Error{denied ? ErrorCode::kIo : ErrorCode::kBadInput,
                 fmt::format("{}: cannot open the calibration history: {}", path, why)};
  }
  sqlite3_busy_timeout(db.db_, kBusyTimeoutMs);
  GYROCAL_TRY(db.prepare());
  return db;
}

HistoryDb::HistoryDb(HistoryDb&& other) noexcept
    : db_(other.db_), path_(std::move(other.path_)), opened_version_(other.opened_version_) {
  other.db_ = nullptr;
}

HistoryDb& HistoryDb::operator=(HistoryDb&& other) noexcept {
  if (this != &other) {
    if (db_) sqlite3_close(db_);
    db_ = other.db_;
    path_ = std::move(other.path_);
    opened_version_ = other.opened_version_;
    other.db_ = nullptr;
  }
  return *this;
}

HistoryDb::~HistoryDb() {
  if (db_) sqlite3_close(db_);
}

Error HistoryDb::error(const char* what) const {
  const int code = sqlite3_errcode(db_);
  const std::string message = sqlite3_errmsg(db_);
  if (code == SQLITE_NOTADB)
    return bad_input(
        fmt::format("{}: not an SQLite database ({}): not a calibration history; "
                    "nothing written (give another file with --history)",
                    path_, message));
  if (code == SQLITE_CORRUPT)
    return bad_input(
        fmt::format("{}: the calibration history is damaged ({}); nothing written "
                    "(move it aside, or give another file with --history)",
                    path_, message));
  const bool system = code == SQLITE_IOERR || code == SQLITE_FULL || code == SQLITE_CANTOPEN ||
                      code == SQLITE_READONLY || code == SQLITE_BUSY || code == SQLITE_LOCKED ||
                      code == SQLITE_PERM;
  return Error{system ? ErrorCode::kIo : ErrorCode::kBadInput,
               fmt::format("{}: {}: {}", path_, what, message)};
}

Status HistoryDb::exec(const char* sql, const char* what) const {
  char* message = nullptr;
  const int rc = sqlite3_exec(db_, sql, nullptr, nullptr, &message);
  sqlite3_free(message);
  if (rc != SQLITE_OK) return error(what);
  return ok_status();
}

Status HistoryDb::prepare() {
  // Whose file: read before anything is written. A file that is not a database fails here.
  const auto pragma_int = [&](const char* sql) -> Result<int64_t> {
    Statement s = prepared(db_, sql);
    if (!s) return error("cannot read the history");
    if (sqlite3_step(s.get()) != SQLITE_ROW) return error("cannot read the history");
    return sqlite3_column_int64(s.get(), 0);
  };
  const auto tables_of = [&]() -> Result<std::vector<std::string>> {
    Statement s = prepared(db_, "SELECT name FROM sqlite_master WHERE type = 'table'");
    if (!s) return error("cannot read the history");
    std::vector<std::string> names;
    int rc;
    while ((rc = sqlite3_step(s.get())) == SQLITE_ROW) names.push_back(column_text(s.get(), 0));
    if (rc != SQLITE_DONE) return error("cannot read the history");
    return names;
  };
  // Checks the file and migrates it inside one write transaction: two benches that open a
  // new file at once see each other's schema, never half of it. A file this user may only
  // read is checked and read as it is.
  const bool read_only = sqlite3_db_readonly(db_, "main") == 1;
  GYROCAL_TRY(exec(read_only ? "BEGIN" : "BEGIN IMMEDIATE", "cannot start a transaction"));
  const auto fail = [&](Error e) {
    (void)exec("ROLLBACK", "rollback");
    return e;
  };
  auto app = pragma_int("PRAGMA application_id");
  if (!app) return fail(app.error());
  auto version = pragma_int("PRAGMA user_version");
  if (!version) return fail(version.error());
  auto tables = tables_of();
  if (!tables) return fail(tables.error());
  const bool fresh = *app == 0 && *version == 0 && tables->empty();
  if (!fresh && *app != kApplicationId)
    return fail(bad_input(fmt::format(
        "{}: another program's SQLite database (application id {:#x}{}): not a calibration "
        "history; nothing written (give another file with --history)",
        path_, *app, tables->empty() ? "" : "; tables " + joined(*tables))));
  if (*version > kSchemaVersion)
    return fail(bad_input(
        fmt::format("{}: a calibration history of a newer gyrocal (schema {}; this one knows up "
                    "to {}); nothing written",
                    path_, *version, kSchemaVersion)));
  opened_version_ = static_cast<int>(*version);
  if (read_only) {
    if (*version != kSchemaVersion)
      return fail(Error{ErrorCode::kIo,
                        fmt::format("{}: a calibration history of an older gyrocal (schema {}), "
                                    "which this user may not write to migrate it",
                                    path_, *version)});
    return exec("COMMIT", "cannot read the history");
  }
  const std::vector<const char*>& migrations = history_migrations();
  for (int64_t v = *version; v < kSchemaVersion; ++v)
    if (Status s = exec(migrations.at(static_cast<size_t>(v)), "cannot migrate the history"); !s)
      return fail(s.error());
  if (*version < kSchemaVersion) {
    const std::string set = fmt::format("PRAGMA application_id = {}; PRAGMA user_version = {}",
                                        kApplicationId, kSchemaVersion);
    if (Status s = exec(set.c_str(), "cannot migrate the history"); !s) return fail(s.error());
  }
  GYROCAL_TRY(exec("COMMIT", "cannot write the history"));
  // WAL: writers append to the log, readers read on; set outside any transaction (a no-op
  // once the file is in WAL).
  GYROCAL_TRY(exec("PRAGMA journal_mode = WAL", "cannot set the journal"));
  return exec("PRAGMA foreign_keys = ON", "cannot set foreign keys");
}

Result<int64_t> HistoryDb::add(const HistoryEntry& e) {
  GYROCAL_TRY(exec("BEGIN IMMEDIATE", "cannot start a transaction"));
  const auto fail = [&](const char* what) {
    Error err = error(what);
    (void)exec("ROLLBACK", "rollback");
    return err;
  };
  Statement insert = prepared(db_,
                              "INSERT INTO calibrations (device, at_utc, kind, session, source, "
                              "trustworthy, format, plan, gyrocal_version, sensors_trusted) "
                              "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)");
  if (!insert) return fail("cannot write the history");
  const std::string trusted = joined(e.sensors_trusted, ",");
  int k = 1;
  for (const std::string* t : {&e.device, &e.at_utc, &e.kind, &e.session, &e.source})
    sqlite3_bind_text(insert.get(), k++, t->c_str(), -1, SQLITE_TRANSIENT);
  sqlite3_bind_int(insert.get(), k++, e.trustworthy ? 1 : 0);
  for (const std::string* t : {&e.format, &e.plan, &e.gyrocal_version, &trusted})
    sqlite3_bind_text(insert.get(), k++, t->c_str(), -1, SQLITE_TRANSIENT);
  if (sqlite3_step(insert.get()) != SQLITE_DONE) return fail("cannot write the history");
  const int64_t id = sqlite3_last_insert_rowid(db_);
  Statement param =
      prepared(db_,
               "INSERT INTO parameters (calibration_id, sensor, name, value, std, unit) "
               "VALUES (?, ?, ?, ?, ?, ?)");
  if (!param) return fail("cannot write the history");
  for (const HistoryParameter& p : e.parameters) {
    sqlite3_reset(param.get());
    sqlite3_bind_int64(param.get(), 1, id);
    sqlite3_bind_text(param.get(), 2, p.sensor.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_text(param.get(), 3, p.name.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_double(param.get(), 4, p.value);
    sqlite3_bind_double(param.get(), 5, p.std);
    sqlite3_bind_text(param.get(), 6, p.unit.c_str(), -1, SQLITE_TRANSIENT);
    if (sqlite3_step(param.get()) != SQLITE_DONE) return fail("cannot write the history");
  }
  GYROCAL_TRY(exec("COMMIT", "cannot write the history"));
  return id;
}

Result<std::vector<HistoryEntry>> HistoryDb::entries(const std::string& device) const {
  Statement s = prepared(db_,
                         "SELECT id, device, at_utc, kind, format, session, source, plan, "
                         "gyrocal_version, trustworthy, sensors_trusted FROM calibrations "
                         "WHERE device = ? ORDER BY at_utc, id");
  if (!s) return error("cannot read the history");
  sqlite3_bind_text(s.get(), 1, device.c_str(), -1, SQLITE_TRANSIENT);
  std::vector<HistoryEntry> out;
  int rc;
  while ((rc = sqlite3_step(s.get())) == SQLITE_ROW) {
    HistoryEntry e;
    e.id = sqlite3_column_int64(s.get(), 0);
    std::string* texts[] = {&e.device,  &e.at_utc, &e.kind, &e.format,
                            &e.session, &e.source, &e.plan, &e.gyrocal_version};
    for (int c = 0; c < 8; ++c) *texts[c] = column_text(s.get(), c + 1);
    e.trustworthy = sqlite3_column_int(s.get(), 9) != 0;
    e.sensors_trusted = split_names(column_text(s.get(), 10));
    out.push_back(std::move(e));
  }
  if (rc != SQLITE_DONE) return error("cannot read the history");
  Statement p = prepared(db_,
                         "SELECT sensor, name, unit, value, std FROM parameters "
                         "WHERE calibration_id = ? ORDER BY rowid");
  if (!p) return error("cannot read the history");
  for (HistoryEntry& e : out) {
    sqlite3_reset(p.get());
    sqlite3_bind_int64(p.get(), 1, e.id);
    while ((rc = sqlite3_step(p.get())) == SQLITE_ROW)
      e.parameters.push_back({column_text(p.get(), 0), column_text(p.get(), 1),
                              column_text(p.get(), 2), sqlite3_column_double(p.get(), 3),
                              sqlite3_column_double(p.get(), 4)});
    if (rc != SQLITE_DONE) return error("cannot read the history");
  }
  return out;
}

Result<std::vector<HistoryDevice>> HistoryDb::devices() const {
  Statement s = prepared(db_,
                         "SELECT device, count(*), min(at_utc), max(at_utc) FROM calibrations "
                         "GROUP BY device ORDER BY device");
  if (!s) return error("cannot read the history");
  std::vector<HistoryDevice> out;
  int rc;
  while ((rc = sqlite3_step(s.get())) == SQLITE_ROW)
    out.push_back({column_text(s.get(), 0), sqlite3_column_int64(s.get(), 1),
                   column_text(s.get(), 2), column_text(s.get(), 3)});
  if (rc != SQLITE_DONE) return error("cannot read the history");
  return out;
}

}  // namespace gyrocal
