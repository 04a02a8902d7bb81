// `export --format ardupilot`: a parameter file as ArduPilot's own .parm files are written (one
// `NAME VALUE` a line, '#' comments), which MAVProxy's `param load`, Mission Planner and the
// firmware's --defaults read, with ArduPilot's calibration parameters in its units
// (docs/export.md):
//   INS_GYROFFS_{X,Y,Z} (rad/s): ArduPilot corrects a gyro as raw − GYROFFS; no scale.
//   INS_ACCOFFS_{X,Y,Z} (m/s²), INS_ACCSCAL_{X,Y,Z}: (raw − ACCOFFS) ⊙ ACCSCAL; no misalignment.
//   COMPASS_OFS_{X,Y,Z} (milligauss, added: the negated hard iron), COMPASS_DIA_{X,Y,Z} and
//   COMPASS_ODI_{X,Y,Z}: M·(raw + OFS), M symmetric with DIA on its diagonal and ODI its xy,
//   xz and yz entries.
#pragma once

#include "core/base/result.hpp"
#include "io/export/target_calibration.hpp"

namespace gyrocal {

// `instance` 0, 1 or 2: INS_GYROFFS / INS_GYR2OFFS / INS_GYR3OFFS, COMPASS_OFS / _OFS2 / _OFS3.
Result<TargetFile> ardupilot_parameters(const TargetCalibration& c, int instance = 0);

}  // namespace gyrocal
