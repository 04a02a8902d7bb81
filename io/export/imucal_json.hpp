// `export --format imucal`: the JSON of the imucal Python library's turntable calibration
// (TurntableCalibrationInfo, format 2.0.0), which its load_calibration_info reads and whose
// calibrate / calibrate_df apply (docs/export.md):
//   acc = R_a⁻¹·K_a⁻¹·(acc_raw − b_a),   gyr = R_g⁻¹·K_g⁻¹·(gyr_raw − K_ga·acc − b_g)
// K diagonal, R with unit rows: gyrocal's sensitivity M = K·R. The raw readings are gyrocal's
// (°/s and g: from_gyr_unit, from_acc_unit); the calibrated ones °/s and m/s².
#pragma once

#include "core/base/result.hpp"
#include "io/export/target_calibration.hpp"

namespace gyrocal {

// An error when the session has no accelerometer calibration: imucal's holds both sensors.
Result<TargetFile> imucal_calibration(const TargetCalibration& c);

}  // namespace gyrocal
