#include "core/checks/placement_watch.hpp"

#include <Eigen/Geometry>
#include <cmath>

#include "core/base/text.hpp"
#include "core/base/units.hpp"
#include "core/checks/pose_check.hpp"

namespace gyrocal {

namespace {
constexpr double kStillDps = 5;  // below this the platter is stopped (a static step)
constexpr double kTurningDps = 20;
constexpr double kGravityStillDeg = 1;  // gravity moving more than this: the cube is handled
}  // namespace

PlacementWatch::PlacementWatch(const Plan& plan, const Step& step, bool has_accel, double window_s)
    : plan_(&plan), step_(&step), has_accel_(has_accel), window_s_(window_s) {}

void PlacementWatch::add(const Sample& s) {
  if (current_.n == 0) current_.t_first = s.t_s;
  current_.t_last = s.t_s;
  ++current_.n;
  current_.gyro += s.gyro_dps;
  current_.accel += s.accel_g;
  if (current_.t_last - current_.t_first < window_s_) return;
  Window done = current_;
  done.gyro /= static_cast<double>(done.n);
  done.accel /= static_cast<double>(done.n);
  before_ = last_;
  last_ = done;
  current_ = Window{};
}

PlacementView PlacementWatch::view() const {
  PlacementView v;
  if (!last_) {
    v.waiting = "waiting for the device's first second of samples";
    return v;
  }
  const double span = last_->t_last - last_->t_first;
  v.rate_hz = span > 0 ? static_cast<double>(last_->n - 1) / span : 0;
  v.rate_dps = last_->gyro.norm();
  v.pose = pose_check(*plan_, *step_, has_accel_ ? std::optional(last_->accel) : std::nullopt,
                      last_->gyro);
  if (!before_) {
    v.waiting = "waiting for one more second of samples";
    return v;
  }
  // A rotating step with a static window starts with the platter stopped (the accelerometer's
  // seconds), and the operator starts it once the step has begun.
  const bool starts_stopped =
      step_->role != StepRole::kStatic && has_accel_ && plan_->turntable.static_window_s > 0;
  const bool rotating = step_->role != StepRole::kStatic && !starts_stopped;
  if (rotating && v.rate_dps < kTurningDps) {
    v.waiting = strf("waiting for the platter to turn (%.1f °/s seen)", v.rate_dps);
    return v;
  }
  if (!rotating && v.rate_dps > kStillDps) {
    v.waiting = starts_stopped ? strf(
                                     "waiting for the platter to stop (%.1f °/s seen): the step "
                                     "starts with it stopped, for the accelerometer",
                                     v.rate_dps)
                               : strf(
                                     "waiting for the platter to stop (%.1f °/s seen): a static "
                                     "step",
                                     v.rate_dps);
    return v;
  }
  if (has_accel_) {
    const Eigen::Vector3d a = last_->accel, b = before_->accel;
    const double moved = std::atan2(a.cross(b).norm(), a.dot(b)) * kDegPerRad;
    if (moved > kGravityStillDeg) {
      v.waiting =
          strf("waiting for the cube to be still (gravity turned %.1f° in a second)", moved);
      return v;
    }
  }
  if (v.pose.status == CheckStatus::kFail) {
    v.waiting = "waiting for the pose: " + v.pose.reason;
    return v;
  }
  if (rotating) {
    const double a = last_->gyro.norm(), b = before_->gyro.norm();
    const double change_pct = 100 * std::abs(a - b) / std::max(a, b);
    if (change_pct > plan_->checks.settle_pct) {
      v.waiting = strf("waiting for the platter to settle: %.2f %% > %.2f %%", change_pct,
                       plan_->checks.settle_pct);
      return v;
    }
  }
  v.ready = true;
  return v;
}

}  // namespace gyrocal
