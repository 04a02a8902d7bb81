// The noise analysis as JSON (docs/noise.md) and as a Kalibr imu.yaml.
#pragma once

#include <array>
#include <nlohmann/json.hpp>
#include <string>

#include "core/noise/noise_terms.hpp"

namespace gyrocal {

struct NoiseReport {
  std::string file;
  double rate_hz = 0;
  int64_t n = 0;
  double duration_s = 0;
  int64_t gaps = 0;
  std::array<AxisNoise, 3> axes;
  std::vector<std::string> warnings;
};

// One reported figure of a term: its JSON key, its label in text, unit and scale from °/s.
struct TermFigure {
  NoiseTerm term;
  const char* key;
  const char* label;
  const char* unit;
  double scale;
};
const std::vector<TermFigure>& term_figures();

nlohmann::json noise_to_json(const NoiseReport& report);
std::string noise_to_text(const NoiseReport& report);
// Kalibr's continuous-time gyroscope noise (rad/s/√Hz, rad/s²/√Hz), the worst axis.
std::string kalibr_imu_yaml(const NoiseReport& report);
// One line per axis for a comment: noise density, ARW, bias instability, rate random walk.
std::vector<std::string> noise_summary_lines(const NoiseReport& report);

}  // namespace gyrocal
