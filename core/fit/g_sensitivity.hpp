// The gyro's g-sensitivity: a bias that follows the specific force f (in g),
//
//   b(f) = b + G·f,   G in °/s per g (row i: gyro axis i's, per g along x, y, z),
//
// from the static windows, where the platter is still and the gyro reads its bias alone, at the
// force the accelerometer reads there (gravity, as each placement turns it). Each gyro axis's
// window means are fitted by least squares on [1, f, t]: that axis's row of G, its bias, and
// the bias's drift over the session — a plan's poses come in an order, so a drift left out
// would read as the force of the poses late in it (the time term is left out where the
// windows' times do not spread over a minute: files each timed from 0). The windows' scatter
// about the fit — their noise, and the bias's walk between them — is estimated from the
// residuals, σ̂² = RSS/dof, and the intervals are Student's t with dof = n − 5 (n − 4 without
// the drift). G = 0 is tested per axis (F with 3 and dof).
//
// On a rotating step the force is along the spin axis, as the rate is, so the gyro's fit takes
// an unmodelled G·f into its gains exactly at the plan's one rate (M − G/|ω|), and into its
// biases at the still steps: G says what the gyro does away from that rate, and at rest.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/base/result.hpp"

namespace gyrocal {

// One static window: the gyro's mean there and the accelerometer's (the specific force).
struct GyroAtRest {
  std::string id;
  Eigen::Vector3d rate_dps = Eigen::Vector3d::Zero();
  Eigen::Vector3d force_g = Eigen::Vector3d::Zero();
  double t_s = 0;  // the window's middle, on the samples' clock
};

struct GSensitivityFit {
  Eigen::Matrix3d g_dps_per_g = Eigen::Matrix3d::Zero();
  Eigen::Matrix3d std_dps_per_g = Eigen::Matrix3d::Zero();
  Eigen::Vector3d bias_dps = Eigen::Vector3d::Zero();  // at zero force
  Eigen::Vector3d bias_std_dps = Eigen::Vector3d::Zero();
  Eigen::Vector3d scatter_dps = Eigen::Vector3d::Zero();  // σ̂ per gyro axis
  bool drift_fitted = false;
  Eigen::Vector3d drift_dps_per_h = Eigen::Vector3d::Zero();  // with drift_fitted
  int windows = 0, dof = 0;
  // Student's 97.5 % point at dof: a 95 % interval is the value ± t95·std.
  double t95 = 0;
  Eigen::Vector3d p_value_zero = Eigen::Vector3d::Ones();  // per gyro axis, G's row = 0
};

// Refused, with the reason: too few windows (two degrees of freedom at least), a figure that is
// not finite, or forces that do not span three directions about their mean (the poses' gravity
// in one plane: G there cannot be told from the bias).
Result<GSensitivityFit> fit_g_sensitivity(const std::vector<GyroAtRest>& windows);

}  // namespace gyrocal
