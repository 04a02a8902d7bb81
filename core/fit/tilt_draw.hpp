// A step's placement error drawn as the rotation it is, for the p-value's parametric bootstrap.
//
// The fit's error model (core/fit/error_model.hpp) gives the placement its first two moments: a
// Gaussian r·M·(I − u·uᵀ)·Mᵀ·λ across u and the tilt's second-order shortening r²λ² along it. A
// real cube tilts by a rotation of θ, so that both come from the same two angles: a step tipped
// far across u is also shortened most along it (by r·(1 − cos θ), θ²/2 exponential, not
// Gaussian). At a fixture of 0.3° the shortening is as large as a minute's noise, and a χ²
// drawn from Gaussian errors no longer has the distribution of the observed one: its p-values
// leaned high (a KS distance of 0.10 over 2000 ideal fits). Drawing the tilt as a rotation
// gives the draws the observed χ²'s distribution.
#pragma once

#include <Eigen/Core>

namespace gyrocal {

struct TiltShape {
  Eigen::Matrix<double, 3, 2> across = Eigen::Matrix<double, 3, 2>::Zero();  // r·M·(e₁ e₂)
  Eigen::Vector3d along = Eigen::Vector3d::Zero();                           // r·M·u
};

// For a step turning at `rate_dps` about `up` (unit) read through `m`; e₁, e₂ any orthonormal
// pair across u (the tilt's distribution turns with it).
TiltShape tilt_shape(const Eigen::Vector3d& up, double rate_dps, const Eigen::Matrix3d& m);

// The shortening's share of the step's known covariance at λ: λ²·along·alongᵀ.
Eigen::Matrix3d tilt_shortening_covariance(const TiltShape& tilt, double lambda);

// The reading's error of a tilt of σ² = λ rad² per direction, from two standard normals `n`,
// less the mean shortening r·λ that the fit takes out of the step's rate.
Eigen::Vector3d tilt_error(const TiltShape& tilt, double lambda, const Eigen::Vector2d& n);

}  // namespace gyrocal
