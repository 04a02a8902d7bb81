// Units and conventions every room shares: angles, the turntable's speed, frequencies as rpm,
// and the names of the sensor axes. One definition each, so that a conversion reads the same
// wherever it is made (docs/model.md).
#pragma once

#include <numbers>

namespace gyrocal {

inline constexpr double kRadPerDeg = std::numbers::pi / 180;
inline constexpr double kDegPerRad = 180 / std::numbers::pi;

// One g, the accelerometer's unit: standard gravity, m/s².
inline constexpr double kMps2PerG = 9.80665;

// A platter at 1 rpm turns 6 °/s: 360° per revolution, 60 s per minute.
inline constexpr double kDpsPerRpm = 6.0;
// A frequency of 1 Hz is 60 revolutions (or cycles) per minute.
inline constexpr double kRpmPerHz = 60.0;

// A turntable's speed is above 0 and below this: a record player turns at 33⅓, 45 or 78 rpm,
// rate tables a few hundred. Anything else is a typing error (rad/s, °/s or Hz for rpm).
inline constexpr double kMaxTurntableRpm = 1000;
constexpr bool plausible_rpm(double rpm) {
  return rpm > 0 && rpm < kMaxTurntableRpm;
}

inline constexpr const char* kAxisNames[3] = {"x", "y", "z"};

}  // namespace gyrocal
