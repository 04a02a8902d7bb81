#include "core/fit/levenberg.hpp"

#include <Eigen/Cholesky>
#include <algorithm>

namespace gyrocal {

LevenbergFit levenberg_marquardt(Eigen::VectorXd theta, const Residuals& residuals,
                                 const ResidualJacobian& jacobian, int max_iterations) {
  LevenbergFit out;
  std::optional<Eigen::VectorXd> r = residuals(theta);
  if (!r) {
    out.theta = std::move(theta);
    return out;
  }
  double chi2 = r->squaredNorm();
  double damping = 1e-3;
  bool converged = false;
  for (; out.iterations < max_iterations && !converged; ++out.iterations) {
    const Eigen::MatrixXd j = jacobian(theta);
    const Eigen::MatrixXd normal = j.transpose() * j;
    const Eigen::VectorXd gradient = j.transpose() * *r;
    bool improved = false;
    for (int attempt = 0; attempt < 30 && !improved; ++attempt) {
      Eigen::MatrixXd damped = normal;
      damped.diagonal() += damping * normal.diagonal();
      const Eigen::VectorXd trial = theta - damped.ldlt().solve(gradient);
      std::optional<Eigen::VectorXd> next;
      if (trial.allFinite()) next = residuals(trial);
      const double next_chi2 = next ? next->squaredNorm() : 0;
      if (next && next->allFinite() && next_chi2 <= chi2) {
        converged = chi2 - next_chi2 <= 1e-12 * (1 + next_chi2);
        theta = trial;
        r = std::move(next);
        chi2 = next_chi2;
        damping = std::max(damping / 10, 1e-12);
        improved = true;
      } else {
        damping *= 10;
      }
    }
    if (!improved) break;
  }
  out.theta = std::move(theta);
  return out;
}

Eigen::MatrixXd central_differences(const std::function<Eigen::VectorXd(const Eigen::VectorXd&)>& f,
                                    const Eigen::VectorXd& theta, const Eigen::VectorXd& step) {
  Eigen::MatrixXd j;
  for (Eigen::Index k = 0; k < theta.size(); ++k) {
    Eigen::VectorXd up = theta, down = theta;
    up[k] += step[k];
    down[k] -= step[k];
    const Eigen::VectorXd column = (f(up) - f(down)) / (2 * step[k]);
    if (k == 0) j.resize(column.size(), theta.size());
    j.col(k) = column;
  }
  return j;
}

}  // namespace gyrocal
