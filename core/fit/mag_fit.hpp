// The magnetometer's hard and soft iron from the rotating steps (NXP/Freescale AN4246's model):
//
//   m_meas = S·m + h,   |m| = B
//
// h the hard iron (an offset the board's own magnets add), S the soft iron (symmetric, its
// determinant 1: its scale cannot be told from B's), B the field's magnitude, all in the
// magnetometer's unit. On the platter the Earth's field turns about the spin axis in the
// sensor frame, so each step's readings trace a circle, and every circle lies on the one
// ellipsoid (m − h)ᵀ·Q·(m − h) = 1, Q = S⁻²/B². The fit: an algebraic ellipsoid fit to start,
// then weighted Gauss–Newton with Levenberg's damping on each reading's radial residual
// d = B·(√((m − h)ᵀQ(m − h)) − 1) (its variance the reading's noise along the gradient), over
// Q's Cholesky factor and h; then the root of that fit's estimating equation less its bias
// from the residual's curvature in the noise (the corrected score: least squares on circles
// that cover part of the ellipsoid is biased by several standard errors); the covariance the
// inverse of JᵀWJ, carried to h, B and S.
//
// A field that is not one sphere within the noise shows in χ²'s p-value; a step whose
// readings sit off the ellipsoid as a whole (its mean residual beyond 4 standard errors) is
// named: another field there, such as the turntable motor's, which depends on where the cube
// sits and so differs from step to step.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "core/base/result.hpp"

namespace gyrocal {

// A circle whose mean residual is beyond this many of its standard errors sits off the
// ellipsoid: another field at that step.
inline constexpr double kMagOffEllipsoidSigma = 4;

// One step's readings, and their noise per axis (its standard deviation).
struct MagCircle {
  std::string id;
  std::vector<Eigen::Vector3d> readings;
  Eigen::Vector3d noise = Eigen::Vector3d::Zero();
  // The readings' scatter with the platter stopped (its static window, one axis's RMS σ), where
  // measured: what the scatter about the ellipsoid should be.
  std::optional<double> still_noise;
};

// A circle whose readings scatter about the ellipsoid more than this many times their noise
// with the platter stopped is not a circle within the noise: a field there turns otherwise than
// the platter (the motor's rotor, a magnet riding on the platter).
inline constexpr double kMagScatterRatio = 1.5;

struct MagCalibration {
  Eigen::Vector3d hard_iron = Eigen::Vector3d::Zero();
  Eigen::Matrix3d soft_iron = Eigen::Matrix3d::Identity();  // symmetric, det 1
  double field_norm = 1;
};

// The field a reading stands for: S⁻¹·(m_meas − h), of magnitude B on the ellipsoid.
Eigen::Vector3d mag_calibrated(const MagCalibration& c, const Eigen::Vector3d& reading);
Eigen::Vector3d mag_reading(const MagCalibration& c, const Eigen::Vector3d& field);

struct MagCircleResidual {
  std::string id;
  double mean_residual = 0, mean_residual_std = 0;  // d's mean over the step, its standard error
  double rms_residual = 0;
  bool off_ellipsoid = false;         // the mean beyond 4 standard errors
  double scatter = 0;                 // d's RMS about its own mean: the circle's own wobble
  std::optional<double> still_noise;  // as its MagCircle's
  bool not_a_circle = false;          // scatter beyond kMagScatterRatio·still_noise
};

struct MagFit {
  MagCalibration calibration;
  Eigen::Vector3d hard_iron_std = Eigen::Vector3d::Zero();
  Eigen::Matrix3d soft_iron_std = Eigen::Matrix3d::Zero();
  double field_norm_std = 0;
  double chi2 = 0;
  int dof = 0;
  std::optional<double> p_value;
  double rms_residual = 0;
  std::vector<MagCircleResidual> circles;
};

// Refused: fewer than two circles or nine readings, a non-finite reading or a noise that is
// not positive, or readings that do not determine an ellipsoid (all in one plane, say).
Result<MagFit> fit_magnetometer(const std::vector<MagCircle>& circles);

}  // namespace gyrocal
