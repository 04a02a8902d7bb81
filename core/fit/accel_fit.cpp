#include "core/fit/accel_fit.hpp"

#include <Eigen/Dense>
#include <cmath>

#include "core/base/distributions.hpp"
#include "core/fit/levenberg.hpp"

namespace gyrocal {

AccelParams AccelParams::from_vector(const AccelVector& t) {
  AccelParams p;
  p.gain = t.head<3>();
  p.alpha_yz_rad = t[3];
  p.alpha_zy_rad = t[4];
  p.alpha_zx_rad = t[5];
  p.bias_g = t.tail<3>();
  return p;
}

AccelVector AccelParams::to_vector() const {
  AccelVector t;
  t << gain, alpha_yz_rad, alpha_zy_rad, alpha_zx_rad, bias_g;
  return t;
}

Eigen::Matrix3d AccelParams::correction() const {
  // T as model.hpp's with α_xz = α_xy = α_yx = 0, times K⁻¹.
  Eigen::Matrix3d t;
  t << 1, -alpha_yz_rad, alpha_zy_rad, 0, 1, -alpha_zx_rad, 0, 0, 1;
  return t * gain.cwiseInverse().asDiagonal();
}

Eigen::Matrix3d AccelParams::sensitivity() const {
  return correction().inverse();
}

Eigen::Vector3d accel_reading(const AccelParams& p, const Eigen::Vector3d& force_g) {
  return p.sensitivity() * force_g + p.bias_g;
}

Eigen::Vector3d accel_calibrated(const AccelParams& p, const Eigen::Vector3d& reading_g) {
  return p.correction() * (reading_g - p.bias_g);
}

namespace {

struct Evaluation {
  Eigen::VectorXd whitened;  // r_i / σ_i
  Eigen::VectorXd residual, sigma;
  double chi2 = 0;
};

Evaluation evaluate(const std::vector<AccelPose>& poses, const AccelVector& theta,
                    double gravity_g) {
  const AccelParams p = AccelParams::from_vector(theta);
  const Eigen::Matrix3d c = p.correction();
  const auto n = static_cast<Eigen::Index>(poses.size());
  Evaluation e{Eigen::VectorXd(n), Eigen::VectorXd(n), Eigen::VectorXd(n), 0};
  for (Eigen::Index i = 0; i < n; ++i) {
    const AccelPose& pose = poses[static_cast<size_t>(i)];
    const Eigen::Vector3d f = c * (pose.mean_g - p.bias_g);
    const double norm = f.norm();
    const Eigen::Vector3d u = norm > 0 ? Eigen::Vector3d(f / norm) : Eigen::Vector3d::UnitZ();
    const Eigen::RowVector3d g = u.transpose() * c;  // ∂|f|/∂a
    e.residual[i] = norm - gravity_g;
    e.sigma[i] = std::sqrt((g.transpose().array() * pose.sem_g.array()).square().sum());
    e.whitened[i] = e.residual[i] / e.sigma[i];
  }
  e.chi2 = e.whitened.squaredNorm();
  return e;
}

// ∂(r_i/σ_i)/∂θ with σ held, each step a millionth of the entry's scale.
Eigen::MatrixXd jacobian(const std::vector<AccelPose>& poses, const AccelVector& theta,
                         double gravity_g, const Eigen::VectorXd& sigma) {
  AccelVector step = AccelVector::Constant(1e-6);
  step.head<3>() = 1e-6 * theta.head<3>().cwiseAbs();
  return sigma.cwiseInverse().asDiagonal() *
         central_differences(
             [&](const Eigen::VectorXd& t) { return evaluate(poses, t, gravity_g).residual; },
             theta, step);
}

}  // namespace

Result<AccelFit> fit_accelerometer(const std::vector<AccelPose>& poses, double gravity_g) {
  if (!(gravity_g > 0) || !std::isfinite(gravity_g))
    return bad_input("the local gravity must be a positive number of g");
  if (poses.size() < kAccelParamCount)
    return bad_input("the accelerometer's fit needs nine static poses or more, not " +
                     std::to_string(poses.size()));
  for (const AccelPose& p : poses)
    if (!p.mean_g.allFinite() || !p.sem_g.allFinite() || !(p.sem_g.array() > 0).all())
      return bad_input("static pose '" + p.id +
                       "': the accelerometer's mean or standard error is not a positive finite "
                       "figure");
  const LevenbergFit solved = levenberg_marquardt(
      AccelParams{}.to_vector(),
      [&](const Eigen::VectorXd& t) -> std::optional<Eigen::VectorXd> {
        if (!(t.head<3>().array() > 0).all()) return std::nullopt;
        return evaluate(poses, t, gravity_g).whitened;
      },
      [&](const Eigen::VectorXd& t) {
        return jacobian(poses, t, gravity_g, evaluate(poses, t, gravity_g).sigma);
      });
  const AccelVector theta = solved.theta;
  const int iterations = solved.iterations;
  const Evaluation at = evaluate(poses, theta, gravity_g);
  const Eigen::MatrixXd j = jacobian(poses, theta, gravity_g, at.sigma);
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(j, Eigen::ComputeFullV);
  const Eigen::VectorXd s = svd.singularValues();
  AccelFit fit;
  fit.params = AccelParams::from_vector(theta);
  if (s[kAccelParamCount - 1] > 1e-12 * s[0]) {
    const Eigen::VectorXd inv_s2 = s.cwiseInverse().cwiseAbs2();
    fit.covariance = svd.matrixV() * inv_s2.asDiagonal() * svd.matrixV().transpose();
    fit.std = fit.covariance.diagonal().cwiseSqrt();
  }
  // Undetermined: the data leave a parameter free (a standard error that the noise alone
  // makes finite, beyond half of a gain, half a radian or half a g).
  if (!(s[kAccelParamCount - 1] > 1e-12 * s[0]) || !(fit.std.array() < 0.5).all())
    return Error{ErrorCode::kUnidentified,
                 "the static poses leave the accelerometer's calibration undetermined: they "
                 "need gravity in at least nine directions, spread over the sphere"};
  fit.chi2 = at.chi2;
  fit.dof = static_cast<int>(poses.size()) - kAccelParamCount;
  if (fit.dof > 0) fit.p_value = chi_square_p_value(fit.chi2, fit.dof);
  fit.iterations = iterations;
  for (size_t i = 0; i < poses.size(); ++i)
    fit.poses.push_back({poses[i].id, at.residual[static_cast<Eigen::Index>(i)],
                         at.sigma[static_cast<Eigen::Index>(i)], std::nullopt});
  return fit;
}

Result<AccelFit> fit_accelerometer_with_loo(const std::vector<AccelPose>& poses, double gravity_g) {
  auto fit = fit_accelerometer(poses, gravity_g);
  if (!fit) return fit;
  for (size_t i = 0; i < poses.size(); ++i) {
    std::vector<AccelPose> others = poses;
    others.erase(others.begin() + static_cast<std::ptrdiff_t>(i));
    auto without = fit_accelerometer(others, gravity_g);
    if (!without) continue;
    // The pose's residual under the others' parameters, and its variance: its own mean's and
    // the others' fit's covariance through ∂|f|/∂θ.
    const std::vector<AccelPose> one = {poses[i]};
    const AccelVector theta = without->params.to_vector();
    const Evaluation at = evaluate(one, theta, gravity_g);
    const Eigen::RowVectorXd grad =
        jacobian(one, theta, gravity_g, Eigen::VectorXd::Ones(1)).row(0);
    const double var = at.sigma[0] * at.sigma[0] + grad * without->covariance * grad.transpose();
    if (var > 0) fit->poses[i].loo_z = at.residual[0] / std::sqrt(var);
  }
  return fit;
}

}  // namespace gyrocal
