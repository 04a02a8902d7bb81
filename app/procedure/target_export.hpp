// A session's calibration in another tool's file (docs/export.md): `export --format px4 |
// ardupilot | openvins | imucal`. The session's fits gathered into what the exporters take
// (io/export/target_calibration.hpp), the sensors chosen, their verdicts checked.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "app/procedure/noise_analysis.hpp"
#include "core/base/result.hpp"
#include "core/fit/fit.hpp"
#include "io/export/px4_params.hpp"
#include "io/export/target_calibration.hpp"
#include "io/session/session_store.hpp"

namespace gyrocal {

// The formats of other tools, as --format names them.
bool is_target_format(const std::string& format);

struct TargetExportOptions {
  std::string format;                // px4, ardupilot, openvins, imucal
  std::vector<std::string> sensors;  // gyro, accel, mag; empty: every one the session fitted
  Px4Options px4;                    // the device ids, instance, vehicle (px4)
  int instance = 0;                  // ardupilot's
  // The magnetometer readings' unit (a replay's are in any unit, docs/csv.md): uT, nT, mG,
  // gauss or T. Empty: µT, the unit of the simulator and of every log gyrocal reads.
  std::string mag_unit;
};

// The session's calibration for the exporters: the gyro's fit (the session's stored one), the
// accelerometer's and the
// magnetometer's where the session fitted them and `sensors` asks for them, the g-sensitivity
// where significant, the noise figures of its first still step (`noise`, analysed by the
// caller). An error when a sensor asked for was not fitted.
// The magnetometer's hard iron and field are given in µT: read in `mag_unit`, and refused
// when the field they give is not the Earth's (a unit mistaken), which PX4's and ArduPilot's
// offsets would carry wrong by a factor.
Result<TargetCalibration> target_calibration(const SessionStore& session, const FitReport& fit,
                                             const std::vector<StaticStepNoise>& noise,
                                             const std::vector<std::string>& sensors,
                                             const std::string& mag_unit = "",
                                             bool with_mag = true);

// Whether the format's file holds a magnetometer (PX4's and ArduPilot's do; OpenVINS's and
// imucal's do not, and their export neither reads nor judges it).
bool format_holds_mag(const std::string& format);

// The target's file of the calibration.
Result<TargetFile> render_target(const TargetCalibration& c, const TargetExportOptions& options);

}  // namespace gyrocal
