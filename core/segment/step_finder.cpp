#include "core/segment/step_finder.hpp"

#include <cmath>
#include <limits>

#include "core/base/text.hpp"
#include "core/base/units.hpp"
#include "core/checks/pose_check.hpp"
#include "core/model/geometry.hpp"
#include "core/segment/stretches.hpp"

namespace gyrocal {

namespace {

// The alignment's costs: a turning stretch no step takes, a step not found, and a match too
// short, against a match's pose error (0 to 1 of the limit). A still stretch no static step
// takes costs nothing: it is a pause.
constexpr double kExtraCost = 10, kMissingCost = 10, kShortCost = 5;
// A still stretch without an accelerometer tells no pose: it matches a static step by order.
constexpr double kUnknownPoseCost = 0.5;
constexpr double kRateTolerance = 0.3;

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double c = a.normalized().dot(b.normalized());
  return std::acos(std::clamp(c, -1.0, 1.0)) * kDegPerRad;
}

bool is_static(const Step& step) {
  return step.role == StepRole::kStatic;
}

// The accelerometer's gain and offset per axis, as the rotating placements show them: each
// one's static window reads gravity raw, and its turning tells the true up (the gyro's rate
// direction, 2–3° off at most). A consumer accelerometer's offsets (the ADXL345's ±150 mg on x
// and y, ±250 mg on z) tilt raw gravity by up to 15°, beyond the poses' limit: the still
// stretches are judged with them taken out.
struct GravityCorrection {
  Eigen::Vector3d gain = Eigen::Vector3d::Ones(), offset_g = Eigen::Vector3d::Zero();
  bool fitted = false;
};

std::optional<Eigen::Vector3d> turning_up(const Stretch& s, const Plan& plan) {
  return Eigen::Vector3d(direction_sign(plan.turntable.direction) * s.rate_direction);
}

// Per axis, raw = gain·up + offset by least squares over the rotating placements; none when
// fewer than three, an axis's up does not vary across them, or the result is beyond belief.
GravityCorrection gravity_correction(const std::vector<Stretch>& stretches, const Plan& plan) {
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> pairs;  // (up, raw gravity)
  for (const Stretch& s : stretches)
    if (s.motion == Motion::kTurning && s.still_before) {
      const Stretch& still = stretches[*s.still_before];
      if (still.accel_mean_g) pairs.emplace_back(*turning_up(s, plan), *still.accel_mean_g);
    }
  GravityCorrection c;
  if (pairs.size() < 3) return c;
  const double n = static_cast<double>(pairs.size());
  for (int a = 0; a < 3; ++a) {
    double su = 0, sg = 0, suu = 0, sug = 0;
    for (const auto& [up, g] : pairs) {
      su += up[a];
      sg += g[a];
      suu += up[a] * up[a];
      sug += up[a] * g[a];
    }
    const double var = suu / n - (su / n) * (su / n);
    if (!(var > 0.02)) return {};
    c.gain[a] = (sug / n - (su / n) * (sg / n)) / var;
    c.offset_g[a] = sg / n - c.gain[a] * su / n;
    if (!(c.gain[a] > 0.7 && c.gain[a] < 1.3 && std::abs(c.offset_g[a]) < 0.5)) return {};
  }
  c.fitted = true;
  return c;
}

// The up axis a stretch shows, in the sensor frame: a turning one's rate direction signed by
// the platter's direction (cw turns about −up), a still one's gravity, corrected.
std::optional<Eigen::Vector3d> measured_up(const Stretch& s, const Plan& plan,
                                           const GravityCorrection& correction) {
  if (s.motion == Motion::kTurning) return turning_up(s, plan);
  if (!s.accel_mean_g) return std::nullopt;
  const Eigen::Vector3d g = (*s.accel_mean_g - correction.offset_g).cwiseQuotient(correction.gain);
  if (!(g.norm() > 0)) return std::nullopt;
  return g.normalized();
}

class Matcher {
 public:
  Matcher(const std::vector<Stretch>& stretches, const Plan& plan, double window_s,
          const GravityCorrection& correction)
      : s_(stretches), plan_(plan), window_s_(window_s), correction_(correction) {}

  // The cost of stretch i taking step j; none when it cannot (another kind, another rate,
  // another face).
  std::optional<double> match_cost(size_t i, size_t j) const {
    const Stretch& s = s_[i];
    const Step& step = plan_.steps[j];
    if (is_static(step) != (s.motion == Motion::kStill)) return std::nullopt;
    if (!is_static(step)) {
      const double rate = step.rpm.value_or(plan_.turntable.rpm) * kDpsPerRpm;
      if (std::abs(s.rate_dps - rate) > kRateTolerance * rate) return std::nullopt;
    }
    double cost = kUnknownPoseCost;
    if (const auto up = measured_up(s, plan_, correction_)) {
      // Raw gravity, when nothing corrected it, within twice the limit: the static steps'
      // poses are 90° apart in gyrocal's plans, and the order tells the rest.
      const double limit =
          plan_.checks.pose_fail_deg * (s.motion == Motion::kStill && !correction_.fitted ? 2 : 1);
      const double off = angle_deg(*up, up_axis(step));
      if (off > limit) return std::nullopt;
      cost = off / limit;
    }
    return cost + (too_short(i, j) ? kShortCost : 0);
  }
  bool too_short(size_t i, size_t j) const {
    const Step& step = plan_.steps[j];
    const double allowed = std::max(0.05 * step.duration_s, 2 * window_s_);
    return s_[i].seconds() < step.duration_s - allowed;
  }
  double skip_cost(size_t i) const { return s_[i].motion == Motion::kTurning ? kExtraCost : 0; }

 private:
  const std::vector<Stretch>& s_;
  const Plan& plan_;
  double window_s_;
  GravityCorrection correction_;
};

std::string seconds_text(double t0, double t1) {
  return strf("%.1f–%.1f s", t0, t1);
}

// `text` padded with spaces to `width` characters (a UTF-8 character is one however many bytes).
std::string padded(const std::string& text, size_t width) {
  size_t characters = 0;
  for (unsigned char c : text) characters += (c & 0xC0) != 0x80;
  return text + std::string(width > characters ? width - characters : 0, ' ');
}

}  // namespace

StepFinding find_plan_steps(std::span<const Sample> samples, const Plan& plan,
                            const Channels& channels) {
  StepFinding out;
  out.steps.resize(plan.steps.size());
  const MotionWindows windows = motion_windows(samples, plan, channels);
  const std::vector<Stretch> s = stretches_of(windows, plan.checks.settle_max_s);
  const double t_zero = samples.empty() ? 0 : samples.front().t_s;
  const GravityCorrection correction = gravity_correction(s, plan);
  const Matcher matcher(s, plan, windows.window_s, correction);
  const size_t m = s.size(), n = plan.steps.size();

  // The ordered alignment of stretches to steps of least cost.
  constexpr double kInf = std::numeric_limits<double>::infinity();
  enum class Move : uint8_t { kNone, kMatch, kSkipStretch, kSkipStep };
  std::vector<std::vector<double>> cost(m + 1, std::vector<double>(n + 1, kInf));
  std::vector<std::vector<Move>> move(m + 1, std::vector<Move>(n + 1, Move::kNone));
  cost[0][0] = 0;
  for (size_t i = 0; i <= m; ++i)
    for (size_t j = 0; j <= n; ++j) {
      if (i > 0 && cost[i - 1][j] + matcher.skip_cost(i - 1) < cost[i][j]) {
        cost[i][j] = cost[i - 1][j] + matcher.skip_cost(i - 1);
        move[i][j] = Move::kSkipStretch;
      }
      if (j > 0 && cost[i][j - 1] + kMissingCost < cost[i][j]) {
        cost[i][j] = cost[i][j - 1] + kMissingCost;
        move[i][j] = Move::kSkipStep;
      }
      if (i > 0 && j > 0) {
        if (const auto c = matcher.match_cost(i - 1, j - 1);
            c && cost[i - 1][j - 1] + *c < cost[i][j]) {
          cost[i][j] = cost[i - 1][j - 1] + *c;
          move[i][j] = Move::kMatch;
        }
      }
    }
  std::vector<std::optional<size_t>> step_of(m), stretch_of(n);
  for (size_t i = m, j = n; i > 0 || j > 0;) {
    const Move mv = move[i][j];
    if (mv == Move::kMatch) {
      step_of[i - 1] = j - 1;
      stretch_of[j - 1] = i - 1;
      --i;
      --j;
    } else if (mv == Move::kSkipStretch) {
      --i;
    } else {
      --j;
    }
  }

  // The steps found.
  for (size_t j = 0; j < n; ++j) {
    if (!stretch_of[j]) continue;
    const Stretch& st = s[*stretch_of[j]];
    FoundStep f;
    f.end = st.end;
    f.first = st.first;
    f.end_s = st.t1_s - t_zero;
    if (st.motion == Motion::kTurning) {
      f.turning_s = st.seconds();
      if (st.still_before) {
        const Stretch& still = s[*st.still_before];
        f.first = still.first;
        f.still_s = still.seconds();
      }
    } else {
      f.still_s = st.seconds();
    }
    f.start_s = samples[f.first].t_s - t_zero;
    if (const auto up = measured_up(st, plan, correction)) f.pose = describe_pose(*up);
    out.steps[j] = f;
  }

  // What does not match, each with its times.
  auto fits = [&](size_t i, size_t j) { return matcher.match_cost(i, j).has_value(); };
  std::vector<bool> explained(m, false);
  for (size_t j = 0; j < n; ++j) {
    const Step& step = plan.steps[j];
    if (stretch_of[j]) {
      const Stretch& st = s[*stretch_of[j]];
      if (matcher.too_short(*stretch_of[j], j))
        out.problems.push_back(
            strf("step %s is too short: %.1f s %s at %s, the plan asks %g s", step.id.c_str(),
                 st.seconds(), st.motion == Motion::kTurning ? "of steady turning" : "still",
                 seconds_text(st.t0_s - t_zero, st.t1_s - t_zero).c_str(), step.duration_s));
      continue;
    }
    // Out of order: a stretch no step took that would have been this one.
    std::optional<size_t> elsewhere;
    for (size_t i = 0; i < m && !elsewhere; ++i)
      if (!step_of[i] && s[i].motion == (is_static(step) ? Motion::kStill : Motion::kTurning) &&
          !explained[i] && fits(i, j) &&
          (s[i].motion == Motion::kTurning || measured_up(s[i], plan, correction)))
        elsewhere = i;
    if (elsewhere) {
      explained[*elsewhere] = true;
      out.problems.push_back(
          strf("step %s (%s) is at %s, out of the plan's order (two steps swapped?)",
               step.id.c_str(), describe_pose_asked(step).c_str(),
               seconds_text(s[*elsewhere].t0_s - t_zero, s[*elsewhere].t1_s - t_zero).c_str()));
    } else {
      out.problems.push_back(strf("step %s (%s, %s) is not in the recording", step.id.c_str(),
                                  describe_pose_asked(step).c_str(),
                                  is_static(step) ? "still" : "turning"));
    }
  }
  for (size_t i = 0; i < m; ++i) {
    if (step_of[i] || explained[i] || s[i].motion != Motion::kTurning) continue;
    const auto up = measured_up(s[i], plan, correction);
    out.problems.push_back(
        strf("the platter turns at %s at %.1f °/s with %s, which no step of the plan takes there",
             seconds_text(s[i].t0_s - t_zero, s[i].t1_s - t_zero).c_str(), s[i].rate_dps,
             up ? describe_pose(*up).c_str() : "an unknown pose"));
  }

  // The table: every stretch and what it is.
  std::vector<std::string> role(m);
  for (size_t i = 0; i < m; ++i) {
    if (step_of[i])
      role[i] = "step " + plan.steps[*step_of[i]].id;
    else if (s[i].motion == Motion::kTurning)
      role[i] = "no step";
    else
      role[i] = "pause";
  }
  for (size_t i = 0; i < m; ++i)
    if (s[i].still_before && step_of[i] && !step_of[*s[i].still_before])
      role[*s[i].still_before] = "static window of step " + plan.steps[*step_of[i]].id;
  for (size_t i = 0; i < m; ++i) {
    const auto up = measured_up(s[i], plan, correction);
    const bool turning = s[i].motion == Motion::kTurning;
    out.table.push_back(strf("%8.1f %8.1f  %-8s %7s  ", s[i].t0_s - t_zero, s[i].t1_s - t_zero,
                             turning ? "turning" : "still",
                             turning ? strf("%.1f", s[i].rate_dps).c_str() : "") +
                        padded(up ? describe_pose(*up) : "", 34) + " " + role[i]);
  }
  return out;
}

}  // namespace gyrocal
