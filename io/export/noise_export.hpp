// The noise analysis as JSON (docs/noise.md) and as a Kalibr imu.yaml.
#pragma once

#include <array>
#include <nlohmann/json.hpp>
#include <string>

#include "core/noise/motion.hpp"
#include "core/noise/noise_terms.hpp"
#include "io/formats/rate_log.hpp"

namespace gyrocal {

struct SensorMotion {
  NoiseSensor sensor = NoiseSensor::kGyro;
  MotionSpan span;  // its peak in the sensor's unit: °/s, or g
};

struct NoiseReport {
  std::string file;
  NoiseSensor sensor = NoiseSensor::kGyro;  // the gyro's °/s or the accelerometer's g
  bool has_accel = false;                   // the record has the accelerometer's columns
  double rate_hz = 0;
  int64_t n = 0;
  double duration_s = 0;
  int64_t gaps = 0;
  std::array<AxisNoise, 3> axes;
  std::vector<std::string> warnings;
  // The part of the record analysed (--from, --to), seconds from its start.
  double from_s = 0, to_s = 0;
  // Where the IMU moved (core/noise/motion.hpp), seen by the analysed sensor or by the record's
  // other one (the accelerometer tilting where the gyro's rate stays under its floor): refused
  // unless allowed, then a warning.
  std::vector<SensorMotion> motion;
};

// One reported figure of a term: its JSON key, its label in text, unit and scale from the
// sensor's own unit (°/s, or g).
struct TermFigure {
  NoiseTerm term;
  const char* key;
  const char* label;
  const char* unit;
  double scale;
};
const std::vector<TermFigure>& term_figures(NoiseSensor sensor = NoiseSensor::kGyro);

nlohmann::json noise_to_json(const NoiseReport& report);
std::string noise_to_text(const NoiseReport& report);
// Kalibr's continuous-time noise, the worst axis: the gyroscope's (rad/s/√Hz, rad/s²/√Hz) and,
// from the same still record's accelerometer columns, the accelerometer's (m/s²/√Hz,
// m/s³/√Hz); without those, a comment saying that they are missing.
// A sensor's worst white noise and random walk over its axes, in its own unit (°/s/√Hz and
// °/s²/√Hz, or g's): what Kalibr's and OpenVINS's filters take. A term the data bound but do
// not show enters at its upper limit: a filter tuned to it errs toward trusting the sensor less.
struct FilterNoise {
  double density = 0, walk = 0;
  bool walk_is_limit = false;
};
FilterNoise filter_noise(const NoiseReport& r);

std::string kalibr_imu_yaml(const NoiseReport& gyro, const NoiseReport* accel = nullptr);
// One line per axis for a comment: noise density, ARW, bias instability, rate random walk.
std::vector<std::string> noise_summary_lines(const NoiseReport& report);

}  // namespace gyrocal
