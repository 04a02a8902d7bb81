// Where the platter's axis points in the sensor frame, and the true rate it imposes.
// Conventions in docs/model.md: u = cos θ·e_p + sin θ·e_s; cw (seen from above) is a negative
// rotation about up, so w = −Ω·u for cw and +Ω·u for ccw; Ω = 6·rpm °/s.
#pragma once

#include <Eigen/Core>
#include <utility>

#include "core/base/units.hpp"
#include "core/model/plan.hpp"

namespace gyrocal {

Eigen::Vector3d up_axis(const Step& step);

// +1 for ccw, −1 for cw: the sign of the platter's rate about the up axis.
double direction_sign(Direction direction);

// The signed rate about u (°/s) that the plan expects for a step, before any measurement.
double nominal_rate_about_up_dps(const Plan& plan, const Step& step);

// Two unit directions across the unit vector u, perpendicular to it and to each other (e₁ from
// x, or y when u lies near x; e₂ = u × e₁): the axes a cube's placement tilts it about.
std::pair<Eigen::Vector3d, Eigen::Vector3d> across_axes(const Eigen::Vector3d& u);

// The true rate vector in the sensor frame for a signed rate about up.
Eigen::Vector3d true_rate_dps(const Step& step, double rate_about_up_dps);

}  // namespace gyrocal
