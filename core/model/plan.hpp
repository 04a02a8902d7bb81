// A plan: the turntable, the steps to capture and the thresholds that judge them.
//
// Each step places the cube with its principal axis p up, tilted by angle θ on a wedge toward
// the secondary axis s, so the platter's up axis seen in the sensor frame is
//   u = cos θ · e_p + sin θ · e_s.
// The turntable turns at `rpm` in `direction`; clockwise seen from above (a record player)
// is a negative rotation about up, so the true rate is w = −Ω·u for cw and +Ω·u for ccw,
// with Ω = 6·rpm in °/s. Steps with role `static` have the turntable stopped (w = 0).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/base/result.hpp"
#include "core/base/units.hpp"
#include "core/model/axis.hpp"
#include "core/model/model.hpp"

namespace gyrocal {

enum class StepRole { kCalibrate, kValidate, kStatic };
enum class Direction { kCw, kCcw };

const char* to_string(StepRole role);
const char* to_string(Direction direction);
std::optional<StepRole> parse_step_role(std::string_view text);
std::optional<Direction> parse_direction(std::string_view text);

struct Step {
  std::string id;
  SignedAxis principal{0, 1};
  SignedAxis secondary{2, 1};
  double tilt_deg = 0;
  double duration_s = 20;
  StepRole role = StepRole::kCalibrate;
  // The operator's measured rpm for this step (a tachometer reading); overrides the plan's.
  std::optional<double> rpm;
};

struct Turntable {
  double rpm = 100.0 / 3.0;
  Direction direction = Direction::kCw;
  // Relative uncertainty of a nominal or operator rpm, in percent. It is one error shared by
  // every step (the same turntable), so it enters the gains as a common scale uncertainty.
  double rpm_std_pct = 0.5;
  // How well a face sits on the platter and a wedge holds its angle, one standard deviation
  // per step. It makes the expected rate uncertain perpendicular to u.
  // The fit estimates it from the residuals (REML); this is the prior it uses when too few
  // degrees of freedom remain to estimate it, and the fixture's expected figure for planning.
  double placement_std_deg = 0.1;
  // The seconds the platter stays stopped at each placement before it is started, the cube
  // still on it: the accelerometer's static window (the platter turning, every vector fixed to
  // it, the centripetal acceleration too, is constant in the sensor frame). 0: none.
  double static_window_s = 3;
  // The local gravity at the bench: the accelerometer's calibrated force at rest has this
  // magnitude (its unit, g, is 9.80665 m/s²).
  double gravity_mps2 = kMps2PerG;
  // The same in the accelerometer's unit, g.
  double gravity_g() const { return gravity_mps2 / kMps2PerG; }
};

// The standard errors a calibration must reach to be trustworthy (the verdict's precision):
// beyond them the plan advisor (`plan check`) calls a parameter weak and names the step that
// would fix it, and the fit is not trustworthy unless its group is in accept_weak.
struct ParamTolerances {
  double max_gain_std = 0.002;       // relative
  double max_alpha_std_rad = 0.002;  // 0.11°
  double max_bias_std_dps = 0.02;
  // The accelerometer's biases (its gains and angles share the gyro's tolerances above).
  double max_accel_bias_std_g = 0.002;
  // Groups the plan accepts beyond their tolerance: the fit stays trustworthy and its exports
  // mark the group weak (firmware may keep its own estimate of it).
  std::vector<ParamBlock> accept_weak;

  double tolerance(ParamBlock block) const;
  bool accepts_weak(ParamBlock block) const;
  // The plan file's [fit] key of a group's tolerance (io/formats/plan_file.cpp), which the
  // verdict names when the group is beyond it.
  static constexpr const char* key(ParamBlock block) {
    return block == ParamBlock::kGain    ? "max_gain_std"
           : block == ParamBlock::kAlpha ? "max_alpha_std_rad"
                                         : "max_bias_std_dps";
  }
};

// What the verdict holds a fit to: the parameters' tolerances and these. The fit takes them
// as they are (FitOptions::verdict).
struct VerdictThresholds : ParamTolerances {
  double p_value_min = 0.001;  // a fit whose χ² p-value is lower is not trustworthy
  double p_value_max = 0.999;  // higher: a warning, the noise is over-stated
  // A fit that nothing can check (no degree of freedom left, no step that can be left out)
  // is "not checked"; true accepts it (exit 0) instead of failing the run (exit 3).
  bool accept_unchecked = false;
  double suspect_sigma = 4.0;  // leave-one-out residual, in its standard errors
  // The fine pose check: a rotating step's calibrated spin axis, predicted by the fit of the
  // others, farther than this from the step's up axis is a crooked cube or a wrong wedge.
  double max_pose_error_deg = 1.0;
};

// The plan's [fit]: the verdict's thresholds, and what goes into the fit and how.
struct FitThresholds : VerdictThresholds {
  double temp_range_c = 2.0;  // steps spanning this many °C: fit b(T) = b0 + b1·(T − T0)
  // Static steps' means enter the fit as zero-rate bias measurements (and, when their
  // temperatures differ, in the bias's temperature model); false leaves them out of both.
  bool use_static = true;
  // Every rotating step's static window, the platter stopped seconds before it turns, enters the
  // fit as a zero-rate measurement of the bias at that placement (with use_static): it ties each
  // step's bias, however the bias wanders between placements. The seed's plan leaves them out.
  bool use_static_windows = true;
  // The gyro's bias wanders between steps as a random walk of K °/s/√s (the rate random walk of
  // its Allan deviation, docs/model.md): estimated with the placement error when
  // `estimate_bias_rw` and the session has still seconds spread over it (every rotating step's
  // static window, the static steps: six or more), otherwise this K (the seed's turning steps
  // alone do not determine it). 0 and no estimate hold the bias constant.
  double bias_rw_dps_per_sqrt_s = 2e-4;
  bool estimate_bias_rw = true;
};

// Thresholds of the live checks (docs/checks.md). A figure beyond `warn` warns, beyond `fail`
// fails the step.
struct CheckThresholds {
  double settle_pct = 0.5;    // two 1 s windows this close in rate (%): the platter has settled
  double settle_max_s = 8;    // longer unsettled fails the rpm check
  double rpm_window_s = 1;    // windows for the steadiness check
  double rpm_warn_pct = 0.5;  // a window's rate away from the step's mean
  double rpm_fail_pct = 1.5;
  double rpm_drift_warn_pct = 1;       // change of rate over the step
  double rpm_nominal_warn_pct = 3;     // reference rpm away from the plan's
  double rpm_nominal_fail_pct = 10;    // the same, beyond belief: a wrong speed or reference
  double rate_mismatch_warn_pct = 10;  // the gyro's rate magnitude away from the reference's
  // A record player set to another of its speeds (16⅔, 33⅓, 45, 78 rpm): one more than
  // record_speed_apart_pct from the plan's that the gyro reads within record_speed_match_pct
  // (a MEMS gyro's scale tolerance) fails the step. The nearest two speeds are 35 % apart.
  double record_speed_match_pct = 6;
  double record_speed_apart_pct = 10;
  double static_rate_fail_dps = 5;     // a static step turning faster is not still
  double stopped_rate_fraction = 0.2;  // below this part of the expected rate: not turning
  double oscillation_warn_dps = 0.5;   // amplitude of a spectral line
  double oscillation_fail_dps = 2.0;
  // The datasheet's resolution, when declared: the effective step fails beyond
  // resolution_fail_factor LSB. Undeclared, a lattice fails only when the noise is too small
  // to average it out of the mean (core/checks/resolution_check.hpp).
  std::optional<double> lsb_dps;
  double resolution_fail_factor = 3;
  // The live pose check decides the face and the wedge, before anything is calibrated: the
  // plan's poses are 15° or more apart, a wrong face 90°, so it fails beyond half of that,
  // which no sensor error of a consumer part reaches (docs/checks.md). The fit judges every
  // pose again, calibrated, to a fraction of a degree (fine_pose_fail_deg).
  double pose_warn_deg = 5;  // the pose read away from the step's up axis
  double pose_fail_deg = 7.5;
  double pose_rate_fail_deg = 7.5;  // without accelerometer: the rate's direction
  // The cube moving during a static window: the accelerometer's scatter beyond its noise, or
  // its drift, g.
  double stillness_warn_g = 0.005;
  double stillness_fail_g = 0.02;
  // Average each step over a whole number of periods of its strongest spectral line.
  bool trim_to_line = false;
};

struct Plan {
  std::string name = "default";
  Turntable turntable;
  FitThresholds fit;
  CheckThresholds checks;
  std::vector<Step> steps;

  const Step* find_step(std::string_view id) const;
};

// The seed's nine configurations (its table 1.1), 20 s each: plan "seed". They cannot
// separate the biases from the placement error (every step turns the same way at one rate).
Plan seed_plan();
// Plan "default": the seed's nine and a static step of 20 s, the platter stopped, which brings
// every parameter within the default tolerances on the default bench (docs/plan.md).
Plan default_plan();
// The cube turned over on each face, the platter stopped: flip-x, flip-y, flip-z (x, y, z
// down), the accelerometer's poses that the seed's one hemisphere lacks.
std::vector<Step> flipped_static_steps(double duration_s);
// A built-in plan by name ("default", "seed"), or none.
std::optional<Plan> builtin_plan(std::string_view name);
inline constexpr const char* kBuiltinPlanNames = "default or seed";

// Checks a plan for things no capture can fix: empty or duplicate ids, ids that are not
// file-name safe, a secondary axis parallel to the principal, out-of-range numbers.
Status validate_plan(const Plan& plan);

}  // namespace gyrocal
