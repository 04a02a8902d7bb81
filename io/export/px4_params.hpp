// `export --format px4`: a QGroundControl parameter file, the tab-separated `vehicle-id
// component-id name value type` rows QGC writes and loads (Parameters → Tools → Load from file),
// with PX4's calibration parameters in PX4's units (docs/export.md):
//   CAL_GYROn_{X,Y,Z}OFF (rad/s): PX4 corrects a gyro as raw − OFF; no scale, no misalignment.
//   CAL_ACCn_{X,Y,Z}OFF (m/s²), CAL_ACCn_{X,Y,Z}SCALE: (raw − OFF) ⊙ SCALE; no misalignment.
//   CAL_MAGn_{X,Y,Z}OFF (gauss), CAL_MAGn_{X,Y,Z}SCALE and _{X,Y,Z}ODIAG: S·(raw − OFF), S
//   symmetric with SCALE on its diagonal and ODIAG its xy, xz and yz entries.
//   CAL_GYROn_ID, CAL_ACCn_ID, CAL_MAGn_ID: the device ids PX4 matches the calibration to.
#pragma once

#include <cstdint>
#include <optional>

#include "core/base/result.hpp"
#include "io/export/target_calibration.hpp"

namespace gyrocal {

struct Px4Options {
  // The sensors' DEVICE_IDs as PX4 reports them (sensor_gyro.device_id, ...): PX4 applies a
  // calibration only to the device whose id it names.
  std::optional<int32_t> gyro_id, accel_id, mag_id;
  int instance = 0;  // CAL_GYRO0 … CAL_GYRO3
  int vehicle_id = 1, component_id = 1;
};

// An error when a sensor the file carries has no device id, or the instance is out of range.
Result<TargetFile> px4_parameters(const TargetCalibration& c, const Px4Options& options);

// A REAL32 as QGC writes it: the float's exact decimal value to 18 places.
std::string qgc_real32(double value);

}  // namespace gyrocal
