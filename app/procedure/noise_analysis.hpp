// `gyrocal noise`'s analysis of a still record, also used by the header export for a session's
// static steps.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/base/result.hpp"
#include "core/noise/motion.hpp"
#include "io/export/noise_export.hpp"
#include "io/formats/rate_log.hpp"
#include "io/session/session_store.hpp"

namespace gyrocal {

// --taus: octave, decade, all, or a comma-separated list of taus in seconds.
Result<std::vector<int64_t>> parse_taus(const std::string& text, int64_t n, double rate_hz);

// Which part of a record to analyse, and whether the IMU may have moved in it: a record in
// which it moved (core/noise/motion.hpp) is refused, naming the spans, unless `allow_motion`
// (then a warning says so).
struct NoiseSelection {
  std::optional<double> from_s, to_s;  // seconds from the record's start
  bool allow_motion = false;
  // A log's topic (docs/logs.md): "sensor_gyro:1"; empty: the one that carries the sensor.
  std::string topic;
};

// What the record's other sensor saw move: the accelerometer's direction turning where the
// gyro's rate stays under its floor (a slow tilt), the gyro turning where the accelerometer's
// mean barely moves (a turn about the vertical).
struct OtherSensorMotion {
  NoiseSensor sensor = NoiseSensor::kAccel;
  MotionFinding finding;  // its spans from the part's start, as find_motion gives them
};

// Reads the record, computes every axis's Allan curve and, with `fit_terms`, its noise terms
// (the axes in parallel). `sensor`: the gyro's columns or the accelerometer's; the other
// sensor's columns, where the record has them, are read first in a pass of their own for the
// motion they saw.
Result<NoiseReport> analyse_noise_file(const std::string& file, const CsvReadOptions& read,
                                       const std::string& taus, bool fit_terms = true,
                                       NoiseSensor sensor = NoiseSensor::kGyro,
                                       const NoiseSelection& selection = {});
// The same for a record already read from `file`, with what its other sensor saw move.
Result<NoiseReport> analyse_rate_log(const RateLog& log, const std::string& file,
                                     const std::string& taus, bool fit_terms = true,
                                     NoiseSensor sensor = NoiseSensor::kGyro,
                                     const NoiseSelection& selection = {},
                                     const std::optional<OtherSensorMotion>& other = std::nullopt);

// A session's static step this long or longer is analysed for its noise (shorter ones hold
// the bias, not an Allan curve).
inline constexpr double kNoiseStepMinS = 60;

// A session's static step captured long enough (kNoiseStepMinS or more) to tell its noise.
struct StaticStepNoise {
  std::string step_id;
  NoiseReport report;
  std::optional<NoiseReport> accel;  // the accelerometer's, when the log has its columns
};
// Every such step of the session, analysed at octave taus: the header export's noise figures
// and the wizard's results. A step in which the IMU moved, by either sensor, is judged as
// `noise` judges a log, and left out: its noise would be the handling's.
Result<std::vector<StaticStepNoise>> analyse_static_steps(const SessionStore& session);

}  // namespace gyrocal
