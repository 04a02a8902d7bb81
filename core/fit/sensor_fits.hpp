// The accelerometer's and the magnetometer's calibrations from one session's steps, each with
// a verdict as the gyro's (core/fit/fit.hpp): consistent (χ²'s p-value at least the plan's
// p_value_min) and precise (every parameter's standard error within its tolerance), or why
// not; or why it was not fitted at all (no such channel, too few poses, undetermined).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/fit/accel_fit.hpp"
#include "core/fit/g_sensitivity.hpp"
#include "core/fit/mag_fit.hpp"
#include "core/model/plan.hpp"

namespace gyrocal {

struct SensorVerdict {
  bool trustworthy = false;
  std::vector<std::string> reasons;  // why not
};

struct AccelResult {
  std::optional<AccelFit> fit;
  std::string not_fitted;  // why there is no fit, when there is none
  SensorVerdict verdict;
  // Why the fit has no temperature model, when it has none (empty without a fit).
  std::string temperature_note;
  // The poses' temperatures span the plan's temp_range_c: a temperature model was wanted.
  bool temperature_spanned = false;
};

struct MagResult {
  std::optional<MagFit> fit;
  std::string not_fitted;
  SensorVerdict verdict;
  // The readings' noise, one σ per axis: given with the circles, or estimated from the fit's
  // residuals (then every standard error rests on it, and χ² has no test left: p_value none).
  double noise = 0;
  bool noise_estimated = false;
};

// The steps' data for both fits: every done step's static window (the accelerometer's poses)
// and every rotating step's magnetometer readings (its circles). `has_*`: the session's source
// delivers the channel at all.
struct SensorInputs {
  bool has_accel = false, has_mag = false;
  std::vector<AccelPose> poses;
  std::vector<MagCircle> circles;
  // The gyro and the accelerometer in every static window: the gyro's g-sensitivity.
  std::vector<GyroAtRest> at_rest;
  // False: the circles' noise is not known (a placeholder); the fit estimates it from its
  // residuals, as for a magnetometer whose noise nothing else measures.
  bool mag_noise_known = true;
};

// The magnetometer's precision, as fractions of the field: a hard iron known to 1 % of the
// field and a soft iron to 0.01 leave a heading error below about 0.6°.
inline constexpr double kMagHardIronStdFraction = 0.01;
inline constexpr double kMagSoftIronStd = 0.01;

// The gyro's g-sensitivity where the static windows determine it, or why not; `significant`:
// some gyro axis's G differs from 0 beyond the 1 % level.
struct GSensitivityResult {
  std::optional<GSensitivityFit> fit;
  std::string not_fitted;
  bool significant = false;
};
inline constexpr double kGSensitivityPValue = 0.01;

// The bias follows the temperature, as the gyro's (core/fit/fit.hpp), where every pose has a
// temperature and they span the plan's temp_range_c; its slope is judged with the bias, over
// that span: the bias anywhere in it known to max_accel_bias_std_g. The slope is kept where
// the poses tell it poorly (one warm-up through the plan ties it to their directions): left
// out, a slope of 0.2 mg/°C over the default plan's poses in a 3.6 °C warm-up passes χ² and
// takes the gains' intervals' coverage to 72 %; kept, the verdict names the weak groups and
// asks for the poses again at another temperature. Where the slope cannot be fitted at all
// (under twelve poses), the constant bias is the calibration and the verdict says why.
AccelResult calibrate_accelerometer(const SensorInputs& in, const Plan& plan);
GSensitivityResult estimate_g_sensitivity(const SensorInputs& in);
MagResult calibrate_magnetometer(const SensorInputs& in, const Plan& plan);

}  // namespace gyrocal
