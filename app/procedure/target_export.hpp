// A session's calibration in another tool's file (docs/export.md): `export --format px4 |
// ardupilot | openvins | imucal`. The session's fits gathered into what the exporters take
// (io/export/target_calibration.hpp), the sensors chosen, their verdicts checked.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "app/procedure/noise_analysis.hpp"
#include "core/base/result.hpp"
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
};

// The session's calibration for the exporters: the gyro's fit, the accelerometer's and the
// magnetometer's where the session fitted them and `sensors` asks for them, the g-sensitivity
// where significant, the noise figures of its first still step (`noise`, analysed by the
// caller). An error when the session has no fit, or a sensor asked for was not fitted.
Result<TargetCalibration> target_calibration(const SessionStore& session,
                                             const std::vector<StaticStepNoise>& noise,
                                             const std::vector<std::string>& sensors);

// The sensors the file would carry whose verdicts are not trustworthy: "accelerometer: REASON;
// ..." each; empty when every one is.
std::vector<std::string> untrustworthy_sensors(const TargetCalibration& c);

// The target's file of the calibration.
Result<TargetFile> render_target(const TargetCalibration& c, const TargetExportOptions& options);

}  // namespace gyrocal
