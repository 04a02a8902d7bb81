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

#include "core/axis.hpp"
#include "core/result.hpp"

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
  double placement_std_deg = 0.1;
};

struct FitThresholds {
  double p_value_min = 0.001;  // a fit whose χ² p-value is lower is not trustworthy
  double suspect_sigma = 4.0;  // leave-one-out residual, in its standard errors
};

struct Plan {
  std::string name = "default";
  Turntable turntable;
  FitThresholds fit;
  std::vector<Step> steps;

  const Step* find_step(std::string_view id) const;
};

// The seed's nine configurations (its table 1.1), 20 s each.
Plan default_plan();

// Checks a plan for things no capture can fix: empty or duplicate ids, ids that are not
// file-name safe, a secondary axis parallel to the principal, out-of-range numbers.
Status validate_plan(const Plan& plan);

}  // namespace gyrocal
