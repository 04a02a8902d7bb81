// Generated magnetometer circles of a known hard and soft iron (core/fit/mag_fit.hpp): what the
// magnetometer's fit is tested against, alone and in the session's verdict.
#pragma once

#include <Eigen/LU>

#include <cmath>
#include <numbers>
#include <random>
#include <vector>

#include "core/fit/mag_fit.hpp"
#include "core/model/geometry.hpp"
#include "core/model/plan.hpp"

namespace gyrocal::testing {

inline MagCalibration mag_truth() {
  MagCalibration c;
  Eigen::Matrix3d s;
  s << 1.04, 0.02, -0.015, 0.02, 0.97, 0.01, -0.015, 0.01, 0.995;
  c.soft_iron = s / std::cbrt(s.determinant());
  c.hard_iron = Eigen::Vector3d(12.5, -7.2, 30.1);
  c.field_norm = 48;  // µT
  return c;
}

// Each step of the seed's plan turns the field about its up axis: a circle of `points`
// readings at inclination 60°, the step's field `field_scale` times the Earth's.
inline std::vector<MagCircle> observe_circles(const MagCalibration& c, std::mt19937_64& rng,
                                              double noise, int points = 120, int odd_step = -1,
                                              double odd_scale = 1) {
  std::normal_distribution<double> normal;
  std::vector<MagCircle> circles;
  const Plan plan = seed_plan();
  const double inclination = std::numbers::pi / 3;
  for (size_t i = 0; i < plan.steps.size(); ++i) {
    const Eigen::Vector3d up = up_axis(plan.steps[i]);
    const auto [e1, e2] = across_axes(up);
    const double b = c.field_norm * (static_cast<int>(i) == odd_step ? odd_scale : 1);
    MagCircle circle;
    circle.id = plan.steps[i].id;
    circle.noise = Eigen::Vector3d::Constant(noise);
    for (int k = 0; k < points; ++k) {
      const double phi = 2 * std::numbers::pi * k / points;
      const Eigen::Vector3d field =
          b * (-std::sin(inclination) * up +
               std::cos(inclination) * (std::cos(phi) * e1 + std::sin(phi) * e2));
      circle.readings.push_back(mag_reading(c, field) +
                                noise * Eigen::Vector3d(normal(rng), normal(rng), normal(rng)));
    }
    circles.push_back(circle);
  }
  return circles;
}

}  // namespace gyrocal::testing
