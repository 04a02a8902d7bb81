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

std::optional<MagnetometerRate> MagnetometerRateEstimator::estimate(std::string* why_not) const {
  auto fail = [&](const char* reason) -> std::optional<MagnetometerRate> {
    if (why_not) *why_not = reason;
    return std::nullopt;
  };
  const auto n = static_cast<Eigen::Index>(points_.size());
  if (n < 20) return fail("fewer than 20 magnetometer samples");

  // Kåsa circle fit: x² + y² + D·x + E·y + F = 0, linear in (D, E, F).
  Eigen::MatrixXd a(n, 3);
  Eigen::VectorXd rhs(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Point& p = points_[i];
    a.row(i) << p.x, p.y, 1.0;
    rhs[i] = -(p.x * p.x + p.y * p.y);
  }
  const Eigen::Vector3d def = a.colPivHouseholderQr().solve(rhs);
  const double cx = -0.5 * def[0], cy = -0.5 * def[1];
  const double r2 = cx * cx + cy * cy - def[2];
  if (!(r2 > 0)) return fail("the magnetometer does not turn in the platter's plane");
  const double radius = std::sqrt(r2);
  double scatter2 = 0;
  for (const Point& p : points_) {
    const double d = std::hypot(p.x - cx, p.y - cy) - radius;
    scatter2 += d * d;
  }
  const double noise = std::sqrt(scatter2 / static_cast<double>(n));
  if (radius < 5 * noise)
    return fail(
        "the field perpendicular to the spin axis is too weak against the magnetometer noise");

  // Unwrapped angle about the fitted centre, and its straight-line fit against time.
  std::vector<double> phi(n);
  double previous = 0, offset = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double raw = std::atan2(points_[i].y - cy, points_[i].x - cx);
    if (i > 0) {
      const double step = raw + offset - previous;
      if (step > std::numbers::pi) offset -= 2 * std::numbers::pi;
      if (step < -std::numbers::pi) offset += 2 * std::numbers::pi;
    }
    phi[i] = raw + offset;
    previous = phi[i];
  }
  const double turns = std::abs(phi.back() - phi.front()) / (2 * std::numbers::pi);
  if (turns < 1) return fail("the platter made less than one turn");

  double t_mean = 0, phi_mean = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    t_mean += points_[i].t;
    phi_mean += phi[i];
  }
  t_mean /= static_cast<double>(n);
  phi_mean /= static_cast<double>(n);
  double stt = 0, stp = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double dt = points_[i].t - t_mean;
    stt += dt * dt;
    stp += dt * (phi[i] - phi_mean);
  }
  const double slope = stp / stt;  // rad/s
  double sse = 0, lag1 = 0, last = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double res = phi[i] - phi_mean - slope * (points_[i].t - t_mean);
    sse += res * res;
    if (i > 0) lag1 += res * last;
    last = res;
  }
  const double rho = sse > 0 ? std::clamp(lag1 / sse, 0.0, 0.99) : 0.0;
  const double slope_se =
      std::sqrt(sse / static_cast<double>(n - 2) / stt) * std::sqrt((1 + rho) / (1 - rho));

  MagnetometerRate out;
  out.rate_about_up_dps = -slope * kDegPerRad;
  out.std_dps = slope_se * kDegPerRad;
  out.circle_radius = radius;
  out.noise = noise;
  out.turns = turns;
  return out;
}

}  // namespace gyrocal
