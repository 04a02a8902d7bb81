// A device's calibrations as `gyrocal history` and the report show them: each parameter's
// change from one calibration to the next, with its standard error and whether it moved
// beyond what both calibrations' errors explain (core/history/parameter_change.hpp), judged
// over every parameter the two have in common.
#pragma once

#include <string>
#include <vector>

#include "core/history/parameter_change.hpp"
#include "io/history/history_db.hpp"

namespace gyrocal {

struct ChangedParameter {
  std::string sensor, name, unit;
  ParameterChange change;
};

struct CalibrationChanges {
  int64_t before_id = 0;
  std::string before_utc;
  double threshold_z = 0;
  std::vector<ChangedParameter> parameters;  // the ones both calibrations hold, in `now`'s order
  int moved_count() const;
};

CalibrationChanges changes_between(const HistoryEntry& before, const HistoryEntry& now);

// The device's calibrations, one a line, then the latest's changes since the one before:
// "gyro bias bx +0.081 ± 0.009 °/s since 2026-11-02: moved".
std::string history_text(const std::string& device, const std::vector<HistoryEntry>& entries);

}  // namespace gyrocal
