// The report's plots as gnuplot scripts (io/report/gnuplot.hpp draws them): plain data in,
// a script out, so every plot is testable as text and drawn by one program.
#pragma once

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "core/dsp/spectrum.hpp"
#include "core/noise/noise_terms.hpp"

namespace gyrocal {

struct StepPoint {
  std::string id;
  Eigen::Vector3d measured = Eigen::Vector3d::Zero();  // the step's mean reading, °/s
  Eigen::Vector3d expected = Eigen::Vector3d::Zero();  // the true rate w (reference × u)
  Eigen::Vector3d residual = Eigen::Vector3d::Zero();  // measured − the fitted model
  Eigen::Vector3d sigma = Eigen::Vector3d::Zero();     // the residual's standard error
};

// Measured − expected per step and axis (what the calibration corrects), with the fitted
// model's prediction − expected beside it.
std::string measured_vs_expected_script(const std::vector<StepPoint>& steps);
// Residuals per step and axis with their ±1σ error bars.
std::string residuals_script(const std::vector<StepPoint>& steps);
// A step's amplitude spectral density per axis at the frequencies `hz`, the lines found labelled.
std::string spectrum_script(const std::string& step_id, const std::vector<double>& hz,
                            const std::array<std::vector<double>, 3>& asd_dps_per_sqrt_hz,
                            const std::vector<SpectralLine>& lines);
// A step's rate per axis about its mean, against time.
std::string trace_script(const std::string& step_id, const std::vector<double>& t_s,
                         const std::array<std::vector<double>, 3>& rate_dps,
                         const Eigen::Vector3d& mean_dps);
// The Allan deviation per axis with its 68 % band, the fitted model and its terms.
// `unit`: the curve's, for the y axis ("°/s", or "g" for an accelerometer's).
std::string allan_script(const std::string& title, const std::array<AxisNoise, 3>& axes,
                         const std::string& unit = "°/s");
// The accelerometer's poses: the magnitude of each static window's mean, raw and calibrated,
// with ±1σ, against the local gravity (g).
struct GravityPoint {
  std::string id;
  double raw_g = 0, calibrated_g = 0, sigma_g = 0;
};
std::string gravity_script(const std::vector<GravityPoint>& poses, double gravity_g);
// The magnetometer's kept readings, step after step: the field's magnitude before calibration
// (the hard and soft iron make it wander over a turn) and after (flat at the field, within the
// noise), the fitted field beside them.
struct FieldTrace {
  std::string id;
  std::vector<double> raw, calibrated;
};
std::string field_script(const std::vector<FieldTrace>& steps, double field_norm);
// Bias against temperature: the static steps' means, and the fitted b0 + b1·(T − T0).
struct TemperaturePoint {
  double temp_c = 0;
  Eigen::Vector3d bias_dps = Eigen::Vector3d::Zero();
};
std::string temperature_script(const std::vector<TemperaturePoint>& points,
                               const std::optional<std::pair<double, double>>& range_c,
                               double reference_c, const Eigen::Vector3d& bias0_dps,
                               const Eigen::Vector3d& slope_dps_per_c);

// A device's calibrations in its history: each parameter of one group against the calibration's
// date, with its 95 % interval (±1.96σ).
struct HistorySeries {
  std::string name;                          // "bias bx"
  std::vector<std::string> at_utc;           // ISO 8601 ("2026-11-02T09:00:00Z"), oldest first
  std::vector<double> value, half_width_95;  // the value and its interval's half-width
};
std::string history_script(const std::string& title, const std::string& unit,
                           const std::vector<HistorySeries>& series);

}  // namespace gyrocal
