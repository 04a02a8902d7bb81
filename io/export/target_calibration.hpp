// A session's calibration as the exporters to other tools take it (docs/export.md): each
// sensor's model in gyrocal's units and axes (the IMU's axes as its source delivers them),
// whether its verdict let it out, and the noise figures of the still steps. The exporters
// (px4_params, ardupilot_params, openvins_yaml, imucal_json) write a target's own file from it,
// in the target's conventions, and say what the target cannot hold and what that costs.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

namespace gyrocal {

struct SensorTrust {
  bool trustworthy = true;
  std::vector<std::string> reasons;  // why not
};

// reading = M·w + b (°/s); gyrocal's correction w = M⁻¹·(reading − b).
struct GyroForExport {
  Eigen::Matrix3d sensitivity = Eigen::Matrix3d::Identity();
  Eigen::Vector3d bias_dps = Eigen::Vector3d::Zero();
  double rate_dps = 200;  // the plan's turntable rate: where a dropped gain's cost is stated
  // The g-sensitivity (°/s per g, row: gyro axis), where the static windows show it beyond the
  // 1 % level; gyrocal's own correction does not apply it.
  std::optional<Eigen::Matrix3d> g_sensitivity_dps_per_g;
  // The bias's temperature slope (°/s per °C) and the span of the session's temperatures.
  std::optional<Eigen::Vector3d> bias_slope_dps_per_c;
  double temp_span_c = 0;
  SensorTrust trust;
};

// reading = M_a·f + b_a (g); the correction f = M_a⁻¹·(reading − b_a), in the accelerometer's
// own frame (docs/model.md).
struct AccelForExport {
  Eigen::Matrix3d sensitivity = Eigen::Matrix3d::Identity();
  Eigen::Vector3d bias_g = Eigen::Vector3d::Zero();
  std::optional<Eigen::Vector3d> bias_slope_g_per_c;
  double temp_span_c = 0;
  SensorTrust trust;
};

// reading = S·m + h (µT), S symmetric with det 1; the field m = S⁻¹·(reading − h), |m| = B.
struct MagForExport {
  Eigen::Matrix3d soft_iron = Eigen::Matrix3d::Identity();
  Eigen::Vector3d hard_iron_ut = Eigen::Vector3d::Zero();
  double field_ut = 50;
  SensorTrust trust;
};

// The worst axis's white noise and random walk (filter_noise), in °/s and g.
struct NoiseForExport {
  double gyro_density_dps = 0, gyro_walk_dps = 0;
  bool gyro_walk_is_limit = false;
  std::optional<double> accel_density_g, accel_walk_g;
  bool accel_walk_is_limit = false;
  std::string measured_on;  // the still step
};

struct TargetCalibration {
  std::string generated_at, gyrocal_version, source, session;
  double rate_hz = 0;  // the samples' rate
  GyroForExport gyro;
  std::optional<AccelForExport> accel;
  std::string accel_absent;  // why there is none, when there is none
  std::optional<MagForExport> mag;
  std::string mag_absent;
  std::optional<NoiseForExport> noise;
  std::string noise_absent;
};

// A target's file, and what the target could not hold of the calibration (each a sentence with
// its cost), which the file's comments carry too and `export` prints on stderr.
struct TargetFile {
  std::string text;
  std::vector<std::string> notes;
};

// Each sensor the file carries that is not trustworthy: "magnetometer: REASON; REASON".
std::vector<std::string> untrustworthy_sensors(const TargetCalibration& c);
// The same as the file marks them: "magnetometer: NOT trustworthy (exported with --force): ...".
std::vector<std::string> untrustworthy_marks(const TargetCalibration& c);

// The comment lines every target's file carries after its own title, each "# ": the session
// and the source, `extra` (the target's own), the untrustworthy marks, then `notes` (what the
// target cannot hold).
std::string provenance_comments(const TargetCalibration& c, const std::vector<std::string>& extra,
                                const std::vector<std::string>& notes);

}  // namespace gyrocal
