// A whole rate log, for the noise analysis, kept as what the Allan deviation needs: per axis
// the running sums S_k = Σ_{i<k} (y_i − y_0) (°/s · samples, or g · samples for the
// accelerometer's columns; k = 0..n; see core/noise/allan.hpp),
// its sample rate (given, or measured from t) and its missing samples. One array per axis, filled
// as the CSV (docs/csv.md) is read.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "core/base/result.hpp"
#include "io/formats/csv_reader.hpp"

namespace gyrocal {

// Whose columns a noise analysis reads: the gyro's (gx, gy, gz, °/s) or the accelerometer's
// (ax, ay, az, g).
enum class NoiseSensor { kGyro, kAccel };
const char* to_string(NoiseSensor sensor);

struct RateLog {
  std::array<std::vector<double>, 3> sums;
  int64_t n = 0;  // rate samples
  double rate_hz = 0;
  double duration_s = 0;
  int64_t gaps = 0;
  std::vector<std::string> notes;  // what the reader let pass (CsvSampleReader::notes)
  uint64_t xxh3 = 0;               // the file's content hash (content_hash.hpp)
  bool has_accel = false;          // the file has the accelerometer's columns too
};

Result<RateLog> load_rate_log(const std::string& path, const CsvReadOptions& options,
                              NoiseSensor sensor = NoiseSensor::kGyro);

}  // namespace gyrocal
