#include "core/fit/mag_fit.hpp"

#include <Eigen/Dense>
#include <cmath>

#include "core/base/distributions.hpp"
#include "core/fit/levenberg.hpp"

namespace gyrocal {

Eigen::Vector3d mag_calibrated(const MagCalibration& c, const Eigen::Vector3d& reading) {
  return c.soft_iron.ldlt().solve(reading - c.hard_iron);
}

Eigen::Vector3d mag_reading(const MagCalibration& c, const Eigen::Vector3d& field) {
  return c.soft_iron * field + c.hard_iron;
}

namespace {

constexpr int kParams = 9;  // Q's Cholesky factor (6, row by row) and h (3)
using Theta = Eigen::Matrix<double, kParams, 1>;

struct Ellipsoid {
  Eigen::Matrix3d q;
  Eigen::Vector3d h;
};

Ellipsoid ellipsoid_of(const Theta& t) {
  Eigen::Matrix3d l = Eigen::Matrix3d::Zero();
  l(0, 0) = t[0];
  l(1, 0) = t[1];
  l(1, 1) = t[2];
  l(2, 0) = t[3];
  l(2, 1) = t[4];
  l(2, 2) = t[5];
  return {l * l.transpose(), t.tail<3>()};
}

// B = det(Q)^(−1/6) (det S = 1) and S = (B²Q)^(−1/2).
MagCalibration calibration_of(const Ellipsoid& e) {
  MagCalibration c;
  c.hard_iron = e.h;
  c.field_norm = std::pow(e.q.determinant(), -1.0 / 6);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(c.field_norm * c.field_norm * e.q);
  c.soft_iron = eig.eigenvectors() * eig.eigenvalues().cwiseSqrt().cwiseInverse().asDiagonal() *
                eig.eigenvectors().transpose();
  return c;
}

struct Reading {
  const Eigen::Vector3d* m;
  const Eigen::Vector3d* noise;
};

struct Evaluation {
  Eigen::VectorXd d, sigma, whitened;
  double chi2 = 0;
  bool ok = false;
};

Evaluation evaluate(const std::vector<Reading>& readings, const Theta& t) {
  const Ellipsoid e = ellipsoid_of(t);
  const double det = e.q.determinant();
  Evaluation out;
  if (!(det > 0) || !std::isfinite(det)) return out;
  const double b = std::pow(det, -1.0 / 6);
  const auto n = static_cast<Eigen::Index>(readings.size());
  out.d.resize(n);
  out.sigma.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Reading& r = readings[static_cast<size_t>(i)];
    const Eigen::Vector3d v = *r.m - e.h;
    const Eigen::Vector3d qv = e.q * v;
    const double rho = std::sqrt(std::max(v.dot(qv), 1e-300));
    out.d[i] = b * (rho - 1);
    out.sigma[i] = b / rho * (qv.array() * r.noise->array()).matrix().norm();
  }
  out.whitened = out.d.cwiseQuotient(out.sigma);
  out.chi2 = out.whitened.squaredNorm();
  out.ok = out.whitened.allFinite();
  return out;
}

// Each step a millionth of the entry, or of Q's first diagonal factor for its other entries.
Theta steps_at(const Theta& t) {
  Theta step;
  for (int k = 0; k < kParams; ++k)
    step[k] = 1e-6 * std::max(std::abs(t[k]), k < 6 ? std::abs(t[0]) : 1.0);
  return step;
}

// ∂(d_i/σ_i)/∂θ with σ held.
Eigen::MatrixXd jacobian(const std::vector<Reading>& readings, const Theta& t,
                         const Eigen::VectorXd& sigma) {
  return sigma.cwiseInverse().asDiagonal() *
         central_differences([&](const Eigen::VectorXd& x) { return evaluate(readings, x).d; }, t,
                             steps_at(t));
}

// The algebraic fit of a general quadric to the readings (centred and scaled for its
// conditioning): the start for the weighted fit; none when it is not an ellipsoid.
std::optional<Theta> algebraic_start(const std::vector<Reading>& readings) {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const Reading& r : readings) centre += *r.m;
  centre /= static_cast<double>(readings.size());
  double scale = 0;
  for (const Reading& r : readings) scale = std::max(scale, (*r.m - centre).cwiseAbs().maxCoeff());
  if (!(scale > 0)) return std::nullopt;
  Eigen::MatrixXd design(static_cast<Eigen::Index>(readings.size()), 10);
  for (size_t i = 0; i < readings.size(); ++i) {
    const Eigen::Vector3d p = (*readings[i].m - centre) / scale;
    design.row(static_cast<Eigen::Index>(i)) << p.x() * p.x(), p.y() * p.y(), p.z() * p.z(),
        2 * p.x() * p.y(), 2 * p.x() * p.z(), 2 * p.y() * p.z(), 2 * p.x(), 2 * p.y(), 2 * p.z(), 1;
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(design, Eigen::ComputeFullV);
  const Eigen::VectorXd v = svd.matrixV().col(9);
  Eigen::Matrix3d a;
  a << v[0], v[3], v[4], v[3], v[1], v[5], v[4], v[5], v[2];
  const Eigen::Vector3d g(v[6], v[7], v[8]);
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(a);
  if (!lu.isInvertible()) return std::nullopt;
  const Eigen::Vector3d h0 = -lu.solve(g);
  const double k = h0.dot(a * h0) - v[9];
  Eigen::Matrix3d q = a / k / (scale * scale);
  const Eigen::LLT<Eigen::Matrix3d> llt(q);
  if (llt.info() != Eigen::Success) return std::nullopt;
  const Eigen::Matrix3d l = llt.matrixL();
  Theta t;
  t << l(0, 0), l(1, 0), l(1, 1), l(2, 0), l(2, 1), l(2, 2), centre + scale * h0;
  return t;
}

// (h, B, S's six entries) from θ, for their covariance.
Eigen::Matrix<double, 10, 1> reported(const Theta& t) {
  const MagCalibration c = calibration_of(ellipsoid_of(t));
  Eigen::Matrix<double, 10, 1> out;
  out << c.hard_iron, c.field_norm, c.soft_iron(0, 0), c.soft_iron(1, 1), c.soft_iron(2, 2),
      c.soft_iron(0, 1), c.soft_iron(0, 2), c.soft_iron(1, 2);
  return out;
}

}  // namespace

Result<MagFit> fit_magnetometer(const std::vector<MagCircle>& circles) {
  std::vector<Reading> readings;
  for (const MagCircle& c : circles) {
    if (!c.noise.allFinite() || !(c.noise.array() > 0).all())
      return bad_input("step '" + c.id + "': the magnetometer's noise must be positive");
    for (const Eigen::Vector3d& m : c.readings) {
      if (!m.allFinite())
        return bad_input("step '" + c.id + "': a magnetometer reading is not finite");
      readings.push_back({&m, &c.noise});
    }
  }
  if (circles.size() < 2 || readings.size() < kParams + 1)
    return bad_input("the magnetometer's fit needs the readings of two rotating steps or more");
  const Error undetermined{ErrorCode::kUnidentified,
                           "the magnetometer's readings do not determine an ellipsoid: they "
                           "need circles in several planes (steps with different axes up)"};
  const std::optional<Theta> start = algebraic_start(readings);
  if (!start) return undetermined;
  if (!evaluate(readings, *start).ok) return undetermined;
  const Theta theta = levenberg_marquardt(
                          *start,
                          [&](const Eigen::VectorXd& t) -> std::optional<Eigen::VectorXd> {
                            Evaluation e = evaluate(readings, t);
                            return e.ok ? std::optional(std::move(e.whitened)) : std::nullopt;
                          },
                          [&](const Eigen::VectorXd& t) {
                            return jacobian(readings, t, evaluate(readings, t).sigma);
                          })
                          .theta;
  const Evaluation at = evaluate(readings, theta);
  const Eigen::MatrixXd j = jacobian(readings, theta, at.sigma);
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(j, Eigen::ComputeFullV);
  const Eigen::VectorXd s = svd.singularValues();
  if (!(s[kParams - 1] > 1e-10 * s[0])) return undetermined;
  const Eigen::MatrixXd cov_theta =
      svd.matrixV() * s.cwiseInverse().cwiseAbs2().asDiagonal() * svd.matrixV().transpose();
  const Eigen::MatrixXd g =
      central_differences([](const Eigen::VectorXd& x) -> Eigen::VectorXd { return reported(x); },
                          theta, steps_at(theta));
  const Eigen::VectorXd sd = (g * cov_theta * g.transpose()).diagonal().cwiseSqrt();
  MagFit fit;
  fit.calibration = calibration_of(ellipsoid_of(theta));
  fit.hard_iron_std = sd.head<3>();
  fit.field_norm_std = sd[3];
  fit.soft_iron_std.diagonal() = sd.segment<3>(4);
  fit.soft_iron_std(0, 1) = fit.soft_iron_std(1, 0) = sd[7];
  fit.soft_iron_std(0, 2) = fit.soft_iron_std(2, 0) = sd[8];
  fit.soft_iron_std(1, 2) = fit.soft_iron_std(2, 1) = sd[9];
  fit.chi2 = at.chi2;
  fit.dof = static_cast<int>(readings.size()) - kParams;
  fit.p_value = chi_square_p_value(fit.chi2, fit.dof);
  fit.rms_residual = std::sqrt(at.d.squaredNorm() / static_cast<double>(at.d.size()));
  Eigen::Index at_reading = 0;
  for (const MagCircle& c : circles) {
    MagCircleResidual r;
    r.id = c.id;
    const auto n = static_cast<Eigen::Index>(c.readings.size());
    if (n > 0) {
      const auto d = at.d.segment(at_reading, n);
      const auto sigma = at.sigma.segment(at_reading, n);
      r.mean_residual = d.mean();
      r.mean_residual_std = std::sqrt(sigma.squaredNorm()) / static_cast<double>(n);
      r.rms_residual = std::sqrt(d.squaredNorm() / static_cast<double>(n));
      r.off_ellipsoid = std::abs(r.mean_residual) > kMagOffEllipsoidSigma * r.mean_residual_std;
      // The scatter about the circle's own offset: an offset is another test's.
      r.scatter = std::sqrt(
          std::max(0.0, r.rms_residual * r.rms_residual - r.mean_residual * r.mean_residual));
      r.still_noise = c.still_noise;
      r.not_a_circle = c.still_noise && r.scatter > kMagScatterRatio * *c.still_noise;
    }
    at_reading += n;
    fit.circles.push_back(r);
  }
  return fit;
}

}  // namespace gyrocal
