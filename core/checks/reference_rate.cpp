#include "core/checks/reference_rate.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/base/units.hpp"
#include "core/model/geometry.hpp"

namespace gyrocal {

const char* to_string(RateSource source) {
  switch (source) {
    case RateSource::kMagnetometer:
      return "magnetometer";
    case RateSource::kOperator:
      return "operator";
    case RateSource::kNominal:
      return "nominal";
  }
  return "nominal";
}

double ReferenceRate::rpm() const {
  return std::abs(rate_about_up_dps) / kDpsPerRpm;
}

MagnetometerRateEstimator::MagnetometerRateEstimator(const Eigen::Vector3d& up) {
  const Eigen::Vector3d u = up.normalized();
  // Any vector not parallel to u gives a perpendicular basis; take the axis least aligned.
  Eigen::Index least = 0;
  u.cwiseAbs().minCoeff(&least);
  Eigen::Vector3d seed = Eigen::Vector3d::Zero();
  seed[least] = 1;
  e1_ = (seed - seed.dot(u) * u).normalized();
  e2_ = u.cross(e1_);
  points_.reserve(kCapacity);
}

void MagnetometerRateEstimator::add(double t_s, const Eigen::Vector3d& mag) {
  if (seen_++ % stride_ != 0) return;
  if (points_.size() == kCapacity) {
    // Keep every other point and halve the rate from now on: memory stays bounded.
    for (size_t i = 0; i < kCapacity / 2; ++i) points_[i] = points_[2 * i];
    points_.resize(kCapacity / 2);
    stride_ *= 2;
    if ((seen_ - 1) % stride_ != 0) return;
  }
  points_.push_back({t_s, mag.dot(e1_), mag.dot(e2_)});
}

namespace {

using Point = MagnetometerRateEstimator::Point;

// The readings' trace in the platter's plane: an ellipse, for the soft iron (a symmetric S,
// core/fit/mag_fit.hpp) makes the field's circle one: m = M·(cos ψ, sin ψ) + centre, ψ the
// platter's angle. Its whitening W = (M·Mᵀ)^(−1/2) maps it back to a circle, and there the
// angle is ±ψ plus a constant (W·M is orthogonal): linear in time at the platter's rate,
// whatever the soft iron, where the angle about a circle fitted to the ellipse would wobble
// twice a turn and make the rate's error look larger than it is.
struct Circle {
  double cx = 0, cy = 0, radius = 0;  // radius: the ellipse's geometric mean semi-axis
  Eigen::Matrix2d whiten = Eigen::Matrix2d::Identity();  // W·radius: onto the circle of `radius`
  double noise = 0;                                      // the points' RMS distance from it
};

// The conic a·u² + b·uv + c·v² + d·u + e·v = 1 by linear least squares, in coordinates centred
// on the points' mean and scaled by their spread (well conditioned whatever the unit). Nothing
// when the points do not lie on an ellipse.
std::optional<Circle> fit_circle(const std::vector<Point>& points) {
  const auto n = static_cast<Eigen::Index>(points.size());
  double mx = 0, my = 0;
  for (const Point& p : points) mx += p.x, my += p.y;
  mx /= static_cast<double>(n), my /= static_cast<double>(n);
  double spread2 = 0;
  for (const Point& p : points) spread2 += (p.x - mx) * (p.x - mx) + (p.y - my) * (p.y - my);
  const double scale = std::sqrt(spread2 / static_cast<double>(n));
  if (!(scale > 0)) return std::nullopt;
  Eigen::MatrixXd a(n, 5);
  for (Eigen::Index i = 0; i < n; ++i) {
    const double u = (points[i].x - mx) / scale, v = (points[i].y - my) / scale;
    a.row(i) << u * u, u * v, v * v, u, v;
  }
  const Eigen::VectorXd conic = a.colPivHouseholderQr().solve(Eigen::VectorXd::Ones(n));
  Eigen::Matrix2d q;
  q << conic[0], conic[1] / 2, conic[1] / 2, conic[2];
  const Eigen::Vector2d linear(conic[3], conic[4]);
  if (!(q.determinant() > 0 && q.trace() > 0)) return std::nullopt;
  const Eigen::Vector2d centre = -0.5 * q.inverse() * linear;
  const double k = 1 + centre.dot(q * centre);
  if (!(k > 0)) return std::nullopt;
  // (w − centre)ᵀ·(q/k)·(w − centre) = 1: the whitening is (q/k)^(1/2), in scaled units.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(q / k);
  const Eigen::Vector2d semi = eig.eigenvalues().cwiseInverse().cwiseSqrt();  // semi-axes
  Circle c;
  c.cx = mx + scale * centre.x();
  c.cy = my + scale * centre.y();
  c.radius = scale * std::sqrt(semi.x() * semi.y());
  // Onto the circle of the geometric mean radius, in the data's own unit.
  c.whiten = eig.eigenvectors() *
             (semi.cwiseInverse() * std::sqrt(semi.x() * semi.y())).asDiagonal() *
             eig.eigenvectors().transpose();
  if (!c.whiten.allFinite() || !(c.radius > 0)) return std::nullopt;
  double scatter2 = 0;
  for (const Point& p : points) {
    const Eigen::Vector2d w = c.whiten * Eigen::Vector2d(p.x - c.cx, p.y - c.cy);
    const double d = w.norm() - c.radius;
    scatter2 += d * d;
  }
  c.noise = std::sqrt(scatter2 / static_cast<double>(n));
  return c;
}

// The angle of each point about the centre on the whitened circle, unwrapped.
std::vector<double> unwrapped_angles(const std::vector<Point>& points, const Circle& c) {
  std::vector<double> phi(points.size());
  double previous = 0, offset = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    const Eigen::Vector2d w = c.whiten * Eigen::Vector2d(points[i].x - c.cx, points[i].y - c.cy);
    const double raw = std::atan2(w.y(), w.x());
    if (i > 0) {
      const double step = raw + offset - previous;
      if (step > std::numbers::pi) offset -= 2 * std::numbers::pi;
      if (step < -std::numbers::pi) offset += 2 * std::numbers::pi;
    }
    phi[i] = raw + offset;
    previous = phi[i];
  }
  return phi;
}

struct AngleRate {
  double slope_rad_s = 0;
  double slope_se = 0;  // widened for the residuals' lag-1 correlation
};

// The straight-line fit of the angle against time.
AngleRate angle_rate(const std::vector<Point>& points, const std::vector<double>& phi) {
  const auto n = static_cast<Eigen::Index>(points.size());
  double t_mean = 0, phi_mean = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    t_mean += points[i].t;
    phi_mean += phi[i];
  }
  t_mean /= static_cast<double>(n);
  phi_mean /= static_cast<double>(n);
  double stt = 0, stp = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double dt = points[i].t - t_mean;
    stt += dt * dt;
    stp += dt * (phi[i] - phi_mean);
  }
  AngleRate r;
  r.slope_rad_s = stp / stt;
  double sse = 0, lag1 = 0, last = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double res = phi[i] - phi_mean - r.slope_rad_s * (points[i].t - t_mean);
    sse += res * res;
    if (i > 0) lag1 += res * last;
    last = res;
  }
  const double rho = sse > 0 ? std::clamp(lag1 / sse, 0.0, 0.99) : 0.0;
  r.slope_se = std::sqrt(sse / static_cast<double>(n - 2) / stt) * std::sqrt((1 + rho) / (1 - rho));
  return r;
}

}  // namespace

std::optional<MagnetometerRate> MagnetometerRateEstimator::estimate(std::string* why_not) const {
  auto fail = [&](const char* reason) -> std::optional<MagnetometerRate> {
    if (why_not) *why_not = reason;
    return std::nullopt;
  };
  if (points_.size() < 20) return fail("fewer than 20 magnetometer samples");
  const std::optional<Circle> circle = fit_circle(points_);
  if (!circle) return fail("the magnetometer does not turn in the platter's plane");
  if (circle->radius < 5 * circle->noise)
    return fail(
        "the field perpendicular to the spin axis is too weak against the magnetometer noise");
  const std::vector<double> phi = unwrapped_angles(points_, *circle);
  const double turns = std::abs(phi.back() - phi.front()) / (2 * std::numbers::pi);
  if (turns < 1) return fail("the platter made less than one turn");
  const AngleRate rate = angle_rate(points_, phi);
  MagnetometerRate out;
  out.rate_about_up_dps = -rate.slope_rad_s * kDegPerRad;
  out.std_dps = rate.slope_se * kDegPerRad;
  out.circle_radius = circle->radius;
  out.noise = circle->noise;
  out.turns = turns;
  return out;
}

}  // namespace gyrocal
