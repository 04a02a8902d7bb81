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

// θ as the quantities the residual is written in: Q = L·Lᵀ, B = det(Q)^(−1/6) = |L₀₀L₁₁L₂₂|^(−1/3).
struct Ellipsoid {
  Eigen::Matrix3d l = Eigen::Matrix3d::Zero();
  Eigen::Vector3d h;
  double b = 0;
  bool ok = false;  // Q positive definite and B finite
};

constexpr int kRow[6] = {0, 1, 1, 2, 2, 2}, kCol[6] = {0, 0, 1, 0, 1, 2};

Ellipsoid ellipsoid_of(const Theta& t) {
  Ellipsoid e;
  for (int k = 0; k < 6; ++k) e.l(kRow[k], kCol[k]) = t[k];
  e.h = t.tail<3>();
  const double diagonal = std::abs(t[0] * t[2] * t[5]);
  e.b = std::pow(diagonal, -1.0 / 3);
  e.ok = diagonal > 0 && std::isfinite(e.b);
  return e;
}

// S = (B²Q)^(−1/2).
MagCalibration calibration_of(const Ellipsoid& e) {
  MagCalibration c;
  c.hard_iron = e.h;
  c.field_norm = e.b;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(e.b * e.b * e.l * e.l.transpose());
  c.soft_iron = eig.eigenvectors() * eig.eigenvalues().cwiseSqrt().cwiseInverse().asDiagonal() *
                eig.eigenvectors().transpose();
  return c;
}

struct Reading {
  const Eigen::Vector3d* m;
  const Eigen::Vector3d* noise;
};

// One reading's radial residual d, its standard deviation σ (the noise along the gradient) and
// g = ∂d/∂θ (σ held), in closed form: with v = m − h, w = Lᵀv and ρ = |w|, ∂ρ/∂L_jk = w_k·v_j/ρ,
// ∂ρ/∂h = −L·w/ρ and ∂B/∂L_ii = −B/(3L_ii).
struct ReadingTerms {
  double d = 0, sigma = 0;
  Theta gradient;
};

ReadingTerms terms_at(const Ellipsoid& e, const Eigen::Vector3d& m, const Eigen::Vector3d& noise) {
  const Eigen::Vector3d v = m - e.h;
  const Eigen::Vector3d w = e.l.transpose() * v;
  const double rho = std::max(w.norm(), 1e-150);
  const Eigen::Vector3d lw = e.l * w;
  ReadingTerms out;
  out.d = e.b * (rho - 1);
  out.sigma = e.b / rho * (lw.array() * noise.array()).matrix().norm();
  for (int k = 0; k < 6; ++k) {
    const double drho = w[kCol[k]] * v[kRow[k]] / rho;
    const double db = kRow[k] == kCol[k] ? -e.b / (3 * e.l(kRow[k], kRow[k])) : 0;
    out.gradient[k] = (rho - 1) * db + e.b * drho;
  }
  out.gradient.tail<3>() = -e.b / rho * lw;
  return out;
}

struct Evaluation {
  Eigen::VectorXd d, sigma, whitened;
  Eigen::MatrixXd jacobian;  // ∂(d_i/σ_i)/∂θ with σ held
  double chi2 = 0;
  bool ok = false;
};

Evaluation evaluate(const std::vector<Reading>& readings, const Theta& t) {
  const Ellipsoid e = ellipsoid_of(t);
  Evaluation out;
  if (!e.ok) return out;
  const auto n = static_cast<Eigen::Index>(readings.size());
  out.d.resize(n);
  out.sigma.resize(n);
  out.jacobian.resize(n, kParams);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Reading& r = readings[static_cast<size_t>(i)];
    const ReadingTerms at = terms_at(e, *r.m, *r.noise);
    out.d[i] = at.d;
    out.sigma[i] = at.sigma;
    out.jacobian.row(i) = at.gradient.transpose() / at.sigma;
  }
  out.whitened = out.d.cwiseQuotient(out.sigma);
  out.chi2 = out.whitened.squaredNorm();
  out.ok = out.whitened.allFinite() && out.jacobian.allFinite();
  return out;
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

// ψ = g·d/σ², one reading's term of least squares' estimating equation Σ ψ_i = 0.
Theta score_term(const Ellipsoid& e, const Eigen::Vector3d& m, const Eigen::Vector3d& noise,
                 Eigen::Matrix<double, kParams, kParams>* information = nullptr) {
  const ReadingTerms at = terms_at(e, m, noise);
  const double weight = 1 / (at.sigma * at.sigma);
  if (information) *information += weight * at.gradient * at.gradient.transpose();
  return at.gradient * (at.d * weight);
}

// Least squares' estimating equation is biased on readings with noise: d is a curved function
// of the reading, so at the truth E[ψ_i] = ½·Σ_k σ_k²·∂²ψ_i/∂m_k² (σ_k the noise of axis k), of
// the order of the noise's variance over the field. On circles that cover part of the
// ellipsoid it moves h, B and S by several standard errors at a few thousand readings a step
// (six at 1 µT of noise). The corrected score Σ (ψ_i − E[ψ_i]) = 0 leaves the estimate
// unbiased to second order in the noise; the other second-order term, from the score's slope
// sharing each reading's noise with its value, is smaller by the number of readings. Each
// second derivative by central differences a thousandth of the field wide. The noise's size is
// the residuals' (σ_k times `noise_scale2`'s root, χ²/dof at least squares), so that readings
// whose noise is given only in shape (a session's magnetometer, its noise unmeasured) are
// corrected as if it were measured. `information` gets Σ g·gᵀ/σ², the score's slope.
Theta corrected_score(const std::vector<Reading>& readings, const Ellipsoid& e, double noise_scale2,
                      Eigen::Matrix<double, kParams, kParams>* information) {
  const double step = 1e-3 * e.b;
  Theta score = Theta::Zero();
  information->setZero();
  for (const Reading& r : readings) {
    const Theta psi = score_term(e, *r.m, *r.noise, information);
    Theta curvature = Theta::Zero();
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d up = *r.m, down = *r.m;
      up[k] += step;
      down[k] -= step;
      curvature += (*r.noise)[k] * (*r.noise)[k] *
                   (score_term(e, up, *r.noise) - 2 * psi + score_term(e, down, *r.noise));
    }
    score += psi - noise_scale2 * curvature / (2 * step * step);
  }
  return score;
}

// From least squares' θ, the root of the corrected score by Gauss–Newton's steps; nothing when
// the steps leave the ellipsoids or do not settle within 10⁻⁶ of a standard error.
std::optional<Theta> corrected_root(const std::vector<Reading>& readings, Theta t,
                                    double noise_scale2) {
  Eigen::Matrix<double, kParams, kParams> information;
  for (int iteration = 0; iteration < 50; ++iteration) {
    const Ellipsoid e = ellipsoid_of(t);
    if (!e.ok) return std::nullopt;
    const Theta score = corrected_score(readings, e, noise_scale2, &information);
    const Theta delta = -information.ldlt().solve(score);
    if (!delta.allFinite()) return std::nullopt;
    t += delta;
    if (delta.dot(information * delta) < 1e-12)
      return ellipsoid_of(t).ok ? std::optional(t) : std::nullopt;
  }
  return std::nullopt;
}

// Each step a millionth of the entry, or of Q's first diagonal factor for its other entries.
Theta steps_at(const Theta& t) {
  Theta step;
  for (int k = 0; k < kParams; ++k)
    step[k] = 1e-6 * std::max(std::abs(t[k]), k < 6 ? std::abs(t[0]) : 1.0);
  return step;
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
  const Theta least_squares =
      levenberg_marquardt(
          *start,
          [&](const Eigen::VectorXd& t) -> std::optional<Eigen::VectorXd> {
            Evaluation e = evaluate(readings, t);
            return e.ok ? std::optional(std::move(e.whitened)) : std::nullopt;
          },
          [&](const Eigen::VectorXd& t) { return evaluate(readings, t).jacobian; })
          .theta;
  const double noise_scale2 =
      evaluate(readings, least_squares).chi2 / static_cast<double>(readings.size() - kParams);
  // Least squares stands where the corrected score's steps do not settle (a fit too poor for a
  // second-order correction to mean anything); its p-value then says so.
  const Theta theta = corrected_root(readings, least_squares, noise_scale2).value_or(least_squares);
  const Evaluation at = evaluate(readings, theta);
  const Eigen::MatrixXd& j = at.jacobian;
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
