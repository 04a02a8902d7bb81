// The accelerometer's and the magnetometer's calibrations in the parameters JSON
// (docs/json.md): `accelerometer` and `magnetometer` beside the gyro's fit, each null where it
// was not fitted, with `accelerometer_note` / `magnetometer_note` saying why.
#pragma once

#include <nlohmann/json.hpp>

#include "core/fit/sensor_fits.hpp"

namespace gyrocal {

nlohmann::json accelerometer_json(const AccelResult& result);
nlohmann::json magnetometer_json(const MagResult& result);

// Both, and their notes, into a fit's document.
void add_sensor_fits(nlohmann::json& document, const AccelResult& accel, const MagResult& mag);
// `gyro_g_sensitivity` (null with `gyro_g_sensitivity_note` saying why) beside them.
void add_g_sensitivity(nlohmann::json& document, const GSensitivityResult& g);

}  // namespace gyrocal
