#include "core/checks/pose_check.hpp"

#include <Eigen/Geometry>
#include <cmath>

#include "core/base/text.hpp"
#include "core/base/units.hpp"
#include "core/model/geometry.hpp"

namespace gyrocal {

namespace {

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * kDegPerRad;
}

std::string signed_axis(int index, double value) {
  std::string s = value < 0 ? "-" : "+";
  s += kAxisNames[index];
  return s;
}
}  // namespace

std::string describe_pose(const Eigen::Vector3d& up) {
  Eigen::Index face = 0;
  up.cwiseAbs().maxCoeff(&face);
  std::string s = std::string(up[face] < 0 ? "-" : "") + kAxisNames[face] + " up";
  const double tilt = std::acos(std::min(1.0, std::abs(up[face]))) * kDegPerRad;
  if (tilt >= 0.5) {
    Eigen::Vector3d rest = up;
    rest[face] = 0;
    Eigen::Index toward = 0;
    rest.cwiseAbs().maxCoeff(&toward);
    s += strf(", tilted %.1f° toward %s", tilt,
              signed_axis(static_cast<int>(toward), rest[toward]).c_str());
  }
  return s;
}

static std::string describe_step(const Step& step) {
  std::string s = step.principal.name() + " up";
  if (step.tilt_deg != 0) {
    const bool negative = (step.secondary.sign < 0) != (step.tilt_deg < 0);
    const std::string toward = std::string(negative ? "-" : "+") + kAxisNames[step.secondary.index];
    s += strf(", %g° toward %s", std::abs(step.tilt_deg), toward.c_str());
  }
  return s;
}

CheckResult pose_check(const Plan& plan, const Step& step,
                       const std::optional<Eigen::Vector3d>& accel, const Eigen::Vector3d& gyro,
                       bool accel_turning) {
  const CheckThresholds& t = plan.checks;
  const Eigen::Vector3d u = up_axis(step);
  CheckResult r;
  const bool turning = step.role != StepRole::kStatic && gyro.norm() >= 1;
  const bool gravity_seen = accel && accel->norm() > 0.1;
  if (gravity_seen && !(accel_turning && turning)) {
    const Eigen::Vector3d seen = accel->normalized();
    r.value = angle_deg(seen, u);
    r.threshold = t.pose_fail_deg;
    const std::string what = describe_pose(seen);
    if (r.value > t.pose_fail_deg) {
      r.status = CheckStatus::kFail;
      r.reason =
          strf("%s; the step expects %s (%.1f° off): place the cube as the step says and redo",
               what.c_str(), describe_step(step).c_str(), r.value);
    } else {
      r.status = r.value > t.pose_warn_deg ? CheckStatus::kWarn : CheckStatus::kPass;
      r.reason = strf("%s, %.1f° from the step's up axis", what.c_str(), r.value);
    }
    return r;
  }
  if (step.role == StepRole::kStatic || gyro.norm() < 1) {
    r.reason = "no accelerometer, and no rotation to judge the pose by";
    return r;
  }
  // The rate turns about −u for cw, +u for ccw.
  const Eigen::Vector3d expected = direction_sign(plan.turntable.direction) * u;
  r.value = angle_deg(gyro.normalized(), expected);
  r.threshold = t.pose_rate_fail_deg;
  const std::string what =
      describe_pose(direction_sign(plan.turntable.direction) * gyro.normalized());
  if (r.value > 90) {
    r.status = CheckStatus::kFail;
    r.reason = strf(
        "the rate turns the wrong way (%.0f° from the step's): is the turntable set to %s, the "
        "cube upside down?",
        r.value, to_string(plan.turntable.direction));
  } else if (r.value > t.pose_rate_fail_deg) {
    r.status = CheckStatus::kFail;
    r.reason = strf(
        "the rotation axis is %s; the step expects %s (%.1f° off): place the cube as the step says "
        "and redo",
        what.c_str(), describe_step(step).c_str(), r.value);
  } else {
    r.status = CheckStatus::kPass;
    r.reason =
        strf("rotation axis %s, %.1f° from the step's (no accelerometer: raw rate direction)",
             what.c_str(), r.value);
  }
  if (gravity_seen && r.status == CheckStatus::kPass) {  // accel_turning: the pull is the offset
    // Gravity read while turning, off the rate's axis by the pull ω²·r across it.
    const Eigen::Vector3d axis = direction_sign(plan.turntable.direction) * gyro.normalized();
    const double off_deg = angle_deg(accel->normalized(), axis);
    const double omega = gyro.norm() * kRadPerDeg;
    const double radius_cm = std::tan(off_deg * kRadPerDeg) * kMps2PerG / (omega * omega) * 100;
    r.reason = strf(
        "rotation axis %s, %.1f° from the step's (no static window: gravity, read while turning, "
        "is %.1f° off the axis, the pull of a cube about %.1f cm from the centre)",
        what.c_str(), r.value, off_deg, radius_cm);
  }
  return r;
}

}  // namespace gyrocal
