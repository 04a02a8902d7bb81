#include "core/fit/error_model.hpp"

namespace gyrocal {

StepErrorCovariance step_error_covariance(const StepErrorInputs& step, const Eigen::Matrix3d& m,
                                          double sem_floor_dps, double lambda_now) {
  StepErrorCovariance c;
  const Eigen::Matrix3d uu = step.up * step.up.transpose();
  const double r = step.rate_about_up_dps;
  const double along_var = step.rate_std_dps * step.rate_std_dps + r * r * lambda_now * lambda_now;
  c.known = along_var * m * uu * m.transpose();
  c.known.diagonal() += step.sem_dps.cwiseMax(sem_floor_dps).cwiseAbs2();
  c.placement = r * r * m * (Eigen::Matrix3d::Identity() - uu) * m.transpose();
  return c;
}

}  // namespace gyrocal
