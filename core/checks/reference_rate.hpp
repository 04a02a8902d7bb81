// The true platter rate of a step, independent of the gyroscope.
//
// The Earth's field is fixed in the world; the sensor turns with the platter about u, so in
// the sensor frame the field's component perpendicular to u turns about u at the platter's
// rate. In a right-handed basis (e1, e2, u) a body turning at rate r about u sees a fixed
// vector turn at −r, so r = −dφ/dt where φ is the field's angle in that plane. The estimator
// keeps a bounded, evenly decimated record of the projected field, fits the ellipse it draws
// (hard iron moves its centre, soft iron makes the circle an ellipse), maps the ellipse back
// onto a circle (there the angle is linear in time, whatever the soft iron), unwraps the angle
// and fits φ(t) = φ0 + φ̇·t. The slope's standard error is inflated for correlated residuals
// (lag-1 autocorrelation).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

namespace gyrocal {

enum class RateSource { kMagnetometer, kOperator, kNominal };
const char* to_string(RateSource source);

struct ReferenceRate {
  double rate_about_up_dps = 0;  // signed: negative for cw
  double std_dps = 0;            // this step's own uncertainty
  RateSource source = RateSource::kNominal;
  double rpm() const;
};

struct MagnetometerRate {
  double rate_about_up_dps = 0;
  double std_dps = 0;
  double circle_radius = 0;  // field component perpendicular to u (the ellipse's mean semi-axis)
  double noise = 0;          // scatter of the samples about the ellipse, same unit
  double turns = 0;
};

class MagnetometerRateEstimator {
 public:
  static constexpr size_t kCapacity = 8192;

  explicit MagnetometerRateEstimator(const Eigen::Vector3d& up);
  void add(double t_s, const Eigen::Vector3d& mag);
  // Empty with a reason when the record cannot give a rate: too short, less than one turn,
  // or a field too weak against its noise in the plane of rotation.
  std::optional<MagnetometerRate> estimate(std::string* why_not = nullptr) const;

  // A field reading projected on the platter's plane, at its time.
  struct Point {
    double t, x, y;
  };

 private:
  Eigen::Vector3d e1_, e2_;
  std::vector<Point> points_;
  int64_t stride_ = 1;
  int64_t seen_ = 0;
};

}  // namespace gyrocal
