#include "core/fit/g_sensitivity.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>

#include "core/base/distributions.hpp"

namespace gyrocal {

namespace {
constexpr int kMinDof = 2;
// The forces' spread about their mean, as the smallest principal axis's σ in g: below it the
// poses' gravity lies in a plane (a plan whose poses are all in one hemisphere still spreads
// about 0.3 g; the flipped cube's 0.7 g).
constexpr double kMinSpreadG = 0.05;
// The windows' times must spread this much for the drift to be told (s, one σ).
constexpr double kMinTimeSpreadS = 60;
}  // namespace

Result<GSensitivityFit> fit_g_sensitivity(const std::vector<GyroAtRest>& windows) {
  const auto n = static_cast<int>(windows.size());
  for (const GyroAtRest& w : windows)
    if (!w.rate_dps.allFinite() || !w.force_g.allFinite() || !std::isfinite(w.t_s))
      return bad_input("static window " + w.id + ": a figure that is not finite");
  double t_mean = 0, t_var = 0;
  for (const GyroAtRest& w : windows) t_mean += w.t_s / std::max(n, 1);
  for (const GyroAtRest& w : windows) t_var += (w.t_s - t_mean) * (w.t_s - t_mean) / std::max(n, 1);
  const bool drift = std::sqrt(t_var) >= kMinTimeSpreadS;
  const int params = drift ? 5 : 4;  // the bias, G's row, and the drift, per gyro axis
  if (n < params + kMinDof)
    return bad_input("the gyro's g-sensitivity needs " + std::to_string(params + kMinDof) +
                     " static windows, the session has " + std::to_string(n));
  Eigen::MatrixXd a(n, params);
  Eigen::MatrixXd y(n, 3);
  for (int k = 0; k < n; ++k) {
    const GyroAtRest& w = windows[static_cast<size_t>(k)];
    a(k, 0) = 1;
    a.block<1, 3>(k, 1) = w.force_g.transpose();
    if (drift) a(k, 4) = (w.t_s - t_mean) / 3600;  // hours from the windows' mean time
    y.row(k) = w.rate_dps.transpose();
  }
  // The forces about their mean must span three directions.
  const Eigen::RowVector3d mean = a.middleCols<3>(1).colwise().mean();
  const Eigen::MatrixXd centred = a.middleCols<3>(1).rowwise() - mean;
  const Eigen::Matrix3d spread = centred.transpose() * centred / n;
  const double least = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(spread).eigenvalues()(0);
  if (!(std::sqrt(std::max(least, 0.0)) >= kMinSpreadG))
    return bad_input(
        "the static windows' gravity lies in a plane (its spread across it is " +
        std::to_string(std::sqrt(std::max(least, 0.0))) +
        " g): the gyro's g-sensitivity there cannot be told from its bias; poses that tilt the "
        "cube out of that plane (the flipped cube's) determine it");
  const Eigen::MatrixXd normal = a.transpose() * a;
  const Eigen::LDLT<Eigen::MatrixXd> solve(normal);
  const Eigen::MatrixXd coef = solve.solve(a.transpose() * y);  // params × 3
  const Eigen::MatrixXd inverse = solve.solve(Eigen::MatrixXd::Identity(params, params));
  GSensitivityFit fit;
  fit.windows = n;
  fit.dof = n - params;
  fit.drift_fitted = drift;
  fit.t95 = student_t_quantile(0.975, fit.dof);
  const Eigen::MatrixXd residual = y - a * coef;
  // Without G: the bias (and drift) alone, for the F test of G's three slopes.
  Eigen::MatrixXd a0(n, params - 3);
  a0.col(0) = a.col(0);
  if (drift) a0.col(1) = a.col(4);
  const Eigen::MatrixXd residual0 = y - a0 * (a0.transpose() * a0).ldlt().solve(a0.transpose() * y);
  for (int i = 0; i < 3; ++i) {
    const double rss = residual.col(i).squaredNorm();
    const double sigma2 = rss / fit.dof;
    fit.scatter_dps[i] = std::sqrt(sigma2);
    fit.bias_dps[i] = coef(0, i);
    fit.bias_std_dps[i] = std::sqrt(sigma2 * inverse(0, 0));
    if (drift) fit.drift_dps_per_h[i] = coef(4, i);
    for (int j = 0; j < 3; ++j) {
      fit.g_dps_per_g(i, j) = coef(1 + j, i);
      fit.std_dps_per_g(i, j) = std::sqrt(sigma2 * inverse(1 + j, 1 + j));
    }
    const double rss0 = residual0.col(i).squaredNorm();
    const double f = rss > 0 ? (rss0 - rss) / 3 / sigma2 : HUGE_VAL;
    fit.p_value_zero[i] =
        std::isfinite(f) ? 1 - regularized_beta(1.5, fit.dof / 2.0, 3 * f / (3 * f + fit.dof)) : 0;
  }
  return fit;
}

}  // namespace gyrocal
