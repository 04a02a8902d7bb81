// A parameter's change between two calibrations of one device, and whether it moved.
//
// Two calibrations' errors are independent (separate sessions), so the change Δ = now − before
// has the standard error σ_Δ = √(σ_now² + σ_before²), and under no change z = Δ/σ_Δ is standard
// normal. A calibration compares every parameter at once (the gyro's twelve, the
// accelerometer's nine, the magnetometer's ten): judged one by one at 5 %, an unchanged device
// would see some parameter "move" most of the time. So the threshold is Bonferroni's over the
// m parameters compared, |z| > z_(1 − α/(2m)), and an unchanged device is called moved in at
// most α = 5 % of comparisons as a whole (tests/core/test_parameter_change.cpp).
#pragma once

namespace gyrocal {

inline constexpr double kHistoryFamilyAlpha = 0.05;

// The |z| beyond which a change is "moved" when `parameters` are compared at once.
double moved_threshold_z(int parameters, double family_alpha = kHistoryFamilyAlpha);

struct ParameterChange {
  double delta = 0, std = 0;  // now − before, and its standard error
  double z = 0;               // delta / std (0 when std is 0 and delta too)
  bool moved = false;         // |z| beyond the threshold
};

ParameterChange parameter_change(double before, double before_std, double now, double now_std,
                                 double threshold_z);

}  // namespace gyrocal
