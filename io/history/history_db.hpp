// A device's calibration history: an SQLite database (default
// ~/.local/share/gyrocal/history.sqlite) with one row a calibration and one a parameter.
//
// The file is gyrocal's by its application id (PRAGMA application_id 'gyca') and its schema's
// version by PRAGMA user_version: a fresh file gets both, one of an older gyrocal is migrated
// step by step in a single transaction, one of a newer gyrocal, another program's database or
// a file that is not a database (or a damaged one) is an error that names it and writes nothing.
// Several benches write at once: the journal is WAL (readers never wait for writers) and a
// writer that finds the database locked waits up to kBusyTimeoutMs for its turn.
#pragma once

#include <sqlite3.h>

#include <cstdint>
#include <string>
#include <vector>

#include "core/base/result.hpp"

namespace gyrocal {

struct HistoryParameter {
  std::string sensor;  // "gyro", "accel", "mag"
  std::string name;    // "bias bx", as the fit's parameters are named
  std::string unit;    // "°/s", "rad", "" for a gain
  double value = 0, std = 0;
};

struct HistoryEntry {
  int64_t id = 0;  // given by the database
  std::string device;
  std::string at_utc;  // ISO 8601
  std::string kind;    // "run" or "export"
  std::string format;  // the export's format (empty for a run)
  std::string session, source, plan, gyrocal_version;
  bool trustworthy = false;                  // the gyro's verdict
  std::vector<std::string> sensors_trusted;  // the sensors whose verdicts were trustworthy
  std::vector<HistoryParameter> parameters;
};

struct HistoryDevice {
  std::string device;
  int64_t calibrations = 0;
  std::string first_utc, last_utc;
};

class HistoryDb {
 public:
  static constexpr int kSchemaVersion = 2;
  static constexpr int32_t kApplicationId = 0x67796361;  // "gyca"
  static constexpr int kBusyTimeoutMs = 10000;

  // Opens the database at `path`, creating it (and its directory) when `create`; a missing
  // file without `create` is an error that says so.
  static Result<HistoryDb> open(const std::string& path, bool create);
  HistoryDb(HistoryDb&& other) noexcept;
  HistoryDb& operator=(HistoryDb&& other) noexcept;
  HistoryDb(const HistoryDb&) = delete;
  HistoryDb& operator=(const HistoryDb&) = delete;
  ~HistoryDb();

  // Adds a calibration, its parameters with it, in one transaction; its id.
  Result<int64_t> add(const HistoryEntry& entry);
  // A device's calibrations, oldest first.
  Result<std::vector<HistoryEntry>> entries(const std::string& device) const;
  Result<std::vector<HistoryDevice>> devices() const;
  // The schema version the file had when opened (0: new), before any migration.
  int opened_version() const { return opened_version_; }
  const std::string& path() const { return path_; }

 private:
  HistoryDb(sqlite3* db, std::string path) : db_(db), path_(std::move(path)) {}
  Status prepare();  // checks whose file it is, migrates, sets WAL
  Status exec(const char* sql, const char* what) const;
  Error error(const char* what) const;

  sqlite3* db_ = nullptr;
  std::string path_;
  int opened_version_ = 0;
};

// The schema's migrations, version k's at index k − 1, each one SQL script; version 1 is the
// schema of the first gyrocal that kept a history.
const std::vector<const char*>& history_migrations();

// $XDG_DATA_HOME/gyrocal/history.sqlite, else ~/.local/share/gyrocal/history.sqlite; empty
// (with the reason in `why`) when there is no home to put it in.
std::string default_history_path(std::string* why = nullptr);
// `given` (--history PATH), else the default one.
std::string history_path(const std::string& given, std::string* why = nullptr);

}  // namespace gyrocal
