#include "io/sources/sim_source.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <thread>

#include "core/base/units.hpp"
#include "core/model/geometry.hpp"
#include "io/sources/source_spec.hpp"

namespace gyrocal {

std::string SimSource::identity() const {
  auto spec = parse_source_spec(spec_);
  if (!spec) return "sim";
  std::string id = "sim";
  const auto option = [&](const char* key) -> std::string {
    const auto it = spec->options.find(key);
    return it == spec->options.end() ? "" : it->second;
  };
  if (const std::string imu = option("imu"); !imu.empty()) {
    const std::string seed = option("seed");
    id += ":imu=" + imu + ",seed=" + (seed.empty() ? "1" : seed);
  }
  if (const std::string config = option("config"); !config.empty()) {
    id += id == "sim" ? ":config=" : ",config=";
    id += config;
  }
  return id;
}

namespace {

// A reading on its sensor's lattice (lsb 0: none), clipped to its range.
double quantised(double x, double lsb, double full_scale) {
  if (lsb > 0) x = std::round(x / lsb) * lsb;
  return std::clamp(x, -full_scale, full_scale);
}

// u tilted by the small angles (a1, a2) about two axes perpendicular to it and to each other:
// with a1, a2 independent N(0, σ²) the tilt is σ per direction across u, as the fit models it.
Eigen::Vector3d perturb(const Eigen::Vector3d& u, double a1_rad, double a2_rad) {
  const auto [e1, e2] = across_axes(u);
  const Eigen::Vector3d rotation = a1_rad * e1 + a2_rad * e2;
  const double angle = rotation.norm();
  return angle > 0 ? Eigen::AngleAxisd(angle, rotation / angle) * u : u;
}
}  // namespace

SimSource::SimSource(SimConfig config, std::string spec)
    : config_(std::move(config)),
      spec_(std::move(spec)),
      sensitivity_(sensitivity_matrix(config_.truth)) {}

Status SimSource::begin_step(const Plan& plan, const Step& step) {
  handling_.reset();
  size_t index = 0;
  double start_s = 0;
  for (; index < plan.steps.size() && plan.steps[index].id != step.id; ++index)
    start_s += static_cast<double>(samples_in(plan, plan.steps[index])) / config_.rate_hz +
               config_.setup_s;
  uint64_t mix = config_.seed * 0x100000001b3ULL + index;
  rng_ = Random(Random::splitmix64(mix));

  step_start_s_ = start_s;
  total_ = samples_in(plan, step);
  // The operator keeps the platter stopped for the static window, then starts it.
  stopped_s_ = lead_s(plan, step) > 0 ? plan.turntable.static_window_s + config_.start_delay_s : 0;
  spin_up_s_ = lead_s(plan, step) > 0 ? config_.spin_up_s : 0;
  emitted_ = 0;

  Step placed = step;
  if (const auto it = config_.tilt_fault_deg.find(step.id); it != config_.tilt_fault_deg.end())
    placed.tilt_deg = it->second;
  const double placement_rad = config_.placement_deg * kRadPerDeg;
  const double tilt1 = placement_rad * rng_.normal(), tilt2 = placement_rad * rng_.normal();
  up_true_ = perturb(up_axis(placed), tilt1, tilt2).normalized();

  // R0 maps the sensor frame to the world with u → up; a random yaw about up.
  const Eigen::Matrix3d to_up =
      Eigen::Quaterniond::FromTwoVectors(up_true_, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Matrix3d yaw =
      Eigen::AngleAxisd(2 * std::numbers::pi * rng_.uniform(), Eigen::Vector3d::UnitZ())
          .toRotationMatrix();
  world_to_sensor0_ = (yaw * to_up).transpose();
  // Where on the platter the cube sits, from a generator of its own: the other draws, and so
  // every seed's bench, stay as they were without it.
  uint64_t where = config_.seed ^ (0xce27'41f0ULL + index);
  Random where_rng(Random::splitmix64(where));
  const double azimuth = 2 * std::numbers::pi * where_rng.uniform();
  const auto [e1, e2] = across_axes(up_true_);
  outward_ = std::cos(azimuth) * e1 + std::sin(azimuth) * e2;
  // The motor's field where the cube sits: a direction of its own at each placement.
  const double z = 2 * where_rng.uniform() - 1, around = 2 * std::numbers::pi * where_rng.uniform();
  motor_field_world_ =
      config_.motor_field_ut * Eigen::Vector3d(std::sqrt(1 - z * z) * std::cos(around),
                                               std::sqrt(1 - z * z) * std::sin(around), z);
  motor_rotor_phase_ = 2 * std::numbers::pi * where_rng.uniform();

  rate_sign_ = step.role == StepRole::kStatic ? 0.0 : direction_sign(plan.turntable.direction);
  omega_dps_ =
      step.rpm.value_or(plan.turntable.rpm) * kDpsPerRpm * (1 + config_.rpm_error_pct / 100);
  ripple_phase_ = 2 * std::numbers::pi * rng_.uniform();
  cos_ripple_phase0_ = std::cos(ripple_phase_);
  phase0_deg_ = 360 * rng_.uniform();
  // The bias's random walk, one path across the whole bench: where it is at this step's start
  // and end, and a Brownian bridge between them as the samples go (read).
  const BiasWalkEnds ends = bias_walk_ends(plan, index);
  bias_walk_ = ends.start;
  bias_walk_end_ = ends.end;
  wall_start_ = std::chrono::steady_clock::now();
  return ok_status();
}

// The walk's value at the start and the end of step `index`, from one generator of its own
// stepped through the steps before it: every step, however often captured or in whatever
// order, sees the same path, and W = 0 when the first step starts.
SimSource::BiasWalkEnds SimSource::bias_walk_ends(const Plan& plan, size_t index) const {
  uint64_t mix = config_.seed ^ 0xb1a5'0a1cULL;
  Random walk_rng(Random::splitmix64(mix));
  const double k = config_.bias_rw_dps_per_sqrt_s;
  // Walks `w` on for `duration_s`.
  auto walk = [&](Eigen::Vector3d& w, double duration_s) {
    const double scale = k * std::sqrt(std::max(0.0, duration_s));
    for (int i = 0; i < 3; ++i) w[i] += scale * walk_rng.normal();
  };
  BiasWalkEnds ends;
  for (size_t j = 0; j <= index && j < plan.steps.size(); ++j) {
    if (j > 0) {
      ends.start = ends.end;
      walk(ends.start, config_.setup_s);
    }
    ends.end = ends.start;
    walk(ends.end, static_cast<double>(samples_in(plan, plan.steps[j])) / config_.rate_hz);
  }
  return ends;
}

// A rotating step begins with the platter stopped (the plan's static window and the operator's
// delay) and its spin-up; its duration is the turning part after them.
double SimSource::lead_s(const Plan& plan, const Step& step) const {
  if (step.role == StepRole::kStatic || !(plan.turntable.static_window_s > 0)) return 0;
  return plan.turntable.static_window_s + config_.start_delay_s + config_.spin_up_s;
}

int64_t SimSource::samples_in(const Plan& plan, const Step& step) const {
  return std::llround((lead_s(plan, step) + step.duration_s) * config_.rate_hz);
}

// The relative slow-down at t (or, with `integral`, its integral from 0 to t, in s): the
// platter recovering after the placement (linear from transient_pct to 0 over transient_s)
// and a touch (touch_pct for touch_s seconds from touch_at_s).
double SimSource::disturbance(double t, bool integral) const {
  double d = 0;
  const double tr = config_.transient_s, p = config_.transient_pct / 100;
  if (tr > 0) {
    const double u = std::min(t, tr);
    d += integral ? p * (u - u * u / (2 * tr)) : (t < tr ? p * (1 - t / tr) : 0);
  }
  if (config_.touch_s > 0 && config_.touch_at_s >= 0) {
    const double q = config_.touch_pct / 100, a = config_.touch_at_s;
    d += integral ? q * std::clamp(t - a, 0.0, config_.touch_s)
                  : (t >= a && t < a + config_.touch_s ? q : 0);
  }
  return d;
}

// The rate is the nominal one with a slow drift, the disturbances and the ripple's sinusoid;
// the angle is its integral.
SimSource::Platter SimSource::platter_at(double t) const {
  if (rate_sign_ == 0 || t < stopped_s_) return {0, phase0_deg_};
  t -= stopped_s_;
  if (t < spin_up_s_) {  // a linear spin-up to the mean speed
    const double u = t / spin_up_s_;
    return {rate_sign_ * omega_dps_ * u, phase0_deg_ + rate_sign_ * omega_dps_ * t * u / 2};
  }
  const double spun_deg = rate_sign_ * omega_dps_ * spin_up_s_ / 2;
  t -= spin_up_s_;
  const double w = 2 * std::numbers::pi * config_.ripple_rpm / kRpmPerHz;
  const double k = config_.rpm_drift_pct_per_min / 100 / 60.0;
  const double phase = w * t + ripple_phase_;
  const double sin_phase = std::sin(phase), cos_phase = std::cos(phase);  // one sincos
  const double rate =
      omega_dps_ * (1 + k * t - disturbance(t, false)) + config_.ripple_dps * sin_phase;
  const double ripple_angle = w > 0 ? config_.ripple_dps / w * (cos_ripple_phase0_ - cos_phase) : 0;
  const double angle = omega_dps_ * (t + 0.5 * k * t * t - disturbance(t, true)) + ripple_angle;
  return {rate_sign_ * rate, phase0_deg_ + spun_deg + rate_sign_ * angle};
}

// One sample on along the bridge from the walk's value at t to its value at the step's end T:
// the mean moves toward the end by dt/(T − t), the spread is K²·dt·(T − t − dt)/(T − t).
void SimSource::advance_bias_walk(double t, double dt) {
  const double left = static_cast<double>(total_) / config_.rate_hz - t;
  if (left <= dt) {
    bias_walk_ = bias_walk_end_;
    return;
  }
  const double spread = config_.bias_rw_dps_per_sqrt_s * std::sqrt(dt * (left - dt) / left);
  for (int i = 0; i < 3; ++i)
    bias_walk_[i] += (bias_walk_end_[i] - bias_walk_[i]) * dt / left + spread * rng_.normal();
}

double SimSource::measure_axis(double x) const {
  if (config_.lsb_dps > 0) x = std::round(x / config_.lsb_dps) * config_.lsb_dps;
  if (config_.truncate_to_int) x = std::trunc(x);
  return std::clamp(x, -config_.full_scale_dps, config_.full_scale_dps);
}

bool SimSource::begin_handling(const Plan& plan, const Step& next) {
  size_t index = 0;
  while (index < plan.steps.size() && plan.steps[index].id != next.id) ++index;
  if (index == 0 || index >= plan.steps.size() || !(config_.setup_s > 0)) return false;
  // Where the step before left the cube, then where the next one finds it.
  if (!begin_step(plan, plan.steps[index - 1])) return false;
  Handling h;
  const double before_s = static_cast<double>(total_) / config_.rate_hz;
  const Platter end = platter_at(before_s);
  h.start_s = step_start_s_ + before_s;
  h.rate_dps = end.rate_dps;
  h.angle_deg = end.angle_deg;
  h.up = up_true_;
  h.world_to_sensor0 = world_to_sensor0_;
  h.bias_from = bias_walk_end_;
  h.spin_down_s = end.rate_dps != 0 ? std::min(config_.spin_up_s, config_.setup_s / 4) : 0;
  const double stopped_deg = h.angle_deg + h.rate_dps * h.spin_down_s / 2;
  auto sensor_to_world = [](const Eigen::Matrix3d& w2s0, double angle_deg) {
    const Eigen::Matrix3d rz =
        Eigen::AngleAxisd(angle_deg * kRadPerDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    return Eigen::Quaterniond(rz * w2s0.transpose()).normalized();
  };
  h.from = sensor_to_world(h.world_to_sensor0, stopped_deg);
  if (!begin_step(plan, next)) return false;
  h.to = sensor_to_world(world_to_sensor0_, platter_at(0).angle_deg);
  h.bias_to = bias_walk_;
  const Eigen::AngleAxisd turn(h.from.conjugate() * h.to);
  h.axis = turn.axis();
  h.turn_rad = turn.angle();
  // The hand lifts the cube a second after the platter stops and sets it down a second before
  // the next step begins.
  const double rest_s = std::min(1.0, config_.setup_s / 8);
  h.lift_s = h.spin_down_s + rest_s;
  h.move_s = std::max(0.0, config_.setup_s - h.lift_s - rest_s);
  total_ = std::llround(config_.setup_s * config_.rate_hz);
  emitted_ = 0;
  uint64_t mix = config_.seed * 0x9e37'79b9ULL + index;
  rng_ = Random(Random::splitmix64(mix));
  handling_ = h;
  wall_start_ = std::chrono::steady_clock::now();
  return true;
}

// The handling's samples: the gyro reads the cube's turn (the platter's as it slows, then the
// hand's), the accelerometer gravity as the cube's pose has it and the hand's tremor, the
// magnetometer the Earth's field.
size_t SimSource::read_handling(std::span<Sample> out, size_t limit) {
  const Handling& h = *handling_;
  const double dt = 1.0 / config_.rate_hz;
  const double white = config_.noise_dps_per_sqrt_hz * std::sqrt(config_.rate_hz);
  const Eigen::Vector3d earth_field(config_.mag_horizontal_ut, 0, config_.mag_vertical_ut);
  size_t n = 0;
  for (; n < std::min(limit, out.size()) && emitted_ < total_; ++n, ++emitted_) {
    const double t = static_cast<double>(emitted_) * dt;
    Sample& s = out[n];
    s.t_s = h.start_s + t;
    Eigen::Vector3d rate_dps = Eigen::Vector3d::Zero();
    Eigen::Quaterniond pose = h.from;
    if (t < h.spin_down_s) {
      const double u = t / h.spin_down_s;
      rate_dps = h.rate_dps * (1 - u) * h.up;
      const double angle_deg = h.angle_deg + h.rate_dps * t * (1 - u / 2);
      pose =
          Eigen::Quaterniond(Eigen::AngleAxisd(angle_deg * kRadPerDeg, Eigen::Vector3d::UnitZ()) *
                             h.world_to_sensor0.transpose());
    } else if (t >= h.lift_s && h.move_s > 0) {
      // A smooth turn: s = 3u² − 2u³ from rest to rest, about one axis fixed in the cube.
      const double u = std::min(1.0, (t - h.lift_s) / h.move_s);
      const double along = u * u * (3 - 2 * u), speed = 6 * u * (1 - u) / h.move_s;
      pose = h.from * Eigen::Quaterniond(Eigen::AngleAxisd(along * h.turn_rad, h.axis));
      rate_dps = speed * h.turn_rad * kDegPerRad * h.axis;
      if (u < 1) rate_dps += 3.0 * Eigen::Vector3d(rng_.normal(), rng_.normal(), rng_.normal());
    }
    const double frac = std::min(1.0, t / config_.setup_s);
    const Eigen::Vector3d bias =
        config_.truth.bias_dps + h.bias_from + (h.bias_to - h.bias_from) * frac;
    const Eigen::Vector3d raw = sensitivity_ * rate_dps + bias;
    for (int i = 0; i < 3; ++i) s.gyro_dps[i] = measure_axis(raw[i] + white * rng_.normal());
    const Eigen::Matrix3d world_to_sensor = pose.toRotationMatrix().transpose();
    const double temp_c = config_.temp_start_c + config_.temp_rate_c_per_h * s.t_s / 3600.0;
    if (config_.accel) {
      Eigen::Vector3d force_g = world_to_sensor * Eigen::Vector3d::UnitZ();
      if (t >= h.lift_s && t < h.lift_s + h.move_s)
        force_g += 0.02 * Eigen::Vector3d(rng_.normal(), rng_.normal(), rng_.normal());
      s.accel_g = accel_reading(config_.accel_truth, force_g) +
                  config_.accel_tc_g_per_c * (temp_c - config_.temp_start_c);
      for (int i = 0; i < 3; ++i)
        s.accel_g[i] = quantised(s.accel_g[i] + config_.accel_noise_g * rng_.normal(),
                                 config_.accel_lsb_g, config_.accel_full_scale_g);
    }
    if (config_.mag) {
      s.mag = config_.mag_soft_iron * (world_to_sensor * earth_field) + config_.mag_offset_ut;
      for (int i = 0; i < 3; ++i)
        s.mag[i] = quantised(s.mag[i] + config_.mag_noise_ut * rng_.normal(), config_.mag_lsb_ut,
                             HUGE_VAL);
    }
    if (config_.temp) s.temp_c = temp_c;
  }
  return n;
}

Result<ReadResult> SimSource::read(std::span<Sample> out, std::chrono::milliseconds timeout) {
  const double dt = 1.0 / config_.rate_hz;
  const double white = config_.noise_dps_per_sqrt_hz * std::sqrt(config_.rate_hz);
  const Eigen::Vector3d earth_field(config_.mag_horizontal_ut, 0, config_.mag_vertical_ut);
  // In real time, hand out a tenth of a second at a time, as a device would, and never more
  // than the timeout's worth (the wait for them is the read's).
  const double chunk_s = std::min(0.1, std::chrono::duration<double>(timeout).count());
  const size_t limit =
      config_.realtime
          ? std::max<size_t>(1, static_cast<size_t>(config_.rate_hz * config_.speed * chunk_s))
          : out.size();
  // The specific force is wanted by the accelerometer and by a g-sensitive gyro, and costs a
  // second evaluation of the platter a sample.
  const bool feels_force = config_.accel || !config_.g_sensitivity_dps_per_g.isZero();
  size_t n = handling_ ? read_handling(out, limit) : 0;
  for (; !handling_ && n < std::min(limit, out.size()) && emitted_ < total_; ++n, ++emitted_) {
    const double t = static_cast<double>(emitted_) * dt;
    Sample& s = out[n];
    s.t_s = step_start_s_ + t;  // bench time: one clock for every step
    const double temp_c =
        config_.temp_start_c + config_.temp_rate_c_per_h * (step_start_s_ + t) / 3600.0;
    const Eigen::Vector3d bias = config_.truth.bias_dps + bias_walk_ +
                                 config_.bias_tc_dps_per_c * (temp_c - config_.temp_start_c);
    advance_bias_walk(t, dt);
    const Platter platter = platter_at(t);
    // The specific force, in g: the reaction to gravity, up, and turning, the pull toward the
    // axis (ω²·r) and, while the rate changes, along the motion (α·r).
    Eigen::Vector3d force_g = Eigen::Vector3d::Zero();
    if (feels_force) {
      const double omega = platter.rate_dps * kRadPerDeg;
      const double alpha = (platter_at(t + dt).rate_dps - platter.rate_dps) * kRadPerDeg / dt;
      const double r_g = config_.radius_m / kMps2PerG;
      const Eigen::Vector3d along = up_true_.cross(outward_);
      force_g = up_true_ - omega * omega * r_g * outward_ + alpha * r_g * along;
    }
    const Eigen::Vector3d raw = sensitivity_ * (platter.rate_dps * up_true_) + bias +
                                config_.g_sensitivity_dps_per_g * force_g;
    for (int i = 0; i < 3; ++i) s.gyro_dps[i] = measure_axis(raw[i] + white * rng_.normal());
    if (config_.accel) {
      s.accel_g = accel_reading(config_.accel_truth, force_g) +
                  config_.accel_tc_g_per_c * (temp_c - config_.temp_start_c);
      for (int i = 0; i < 3; ++i)
        s.accel_g[i] = quantised(s.accel_g[i] + config_.accel_noise_g * rng_.normal(),
                                 config_.accel_lsb_g, config_.accel_full_scale_g);
    }
    // The magnetometer at its own rate: a reading when its clock ticks, less the ones missed.
    const bool mag_reads =
        config_.mag &&
        (config_.mag_rate_hz <= 0 || emitted_ == 0 ||
         std::floor(static_cast<double>(emitted_) * config_.mag_rate_hz / config_.rate_hz) !=
             std::floor(static_cast<double>(emitted_ - 1) * config_.mag_rate_hz / config_.rate_hz));
    const bool mag_missed =
        mag_reads && config_.mag_dropout > 0 && rng_.uniform() < config_.mag_dropout;
    if (config_.mag && !(mag_reads && !mag_missed)) s.mag.setConstant(kNoReading);
    if (mag_reads && !mag_missed) {
      // The room's field: the Earth's, the motor's, and its rotor's, turning while the motor
      // runs (a record player's switch starts motor and platter together).
      Eigen::Vector3d field_world = earth_field + motor_field_world_;
      if (config_.motor_rotor_ut > 0 && platter.rate_dps != 0) {
        const double rotor =
            motor_rotor_phase_ + 2 * std::numbers::pi * config_.ripple_rpm / 60 * t;
        field_world +=
            config_.motor_rotor_ut * Eigen::Vector3d(std::cos(rotor), std::sin(rotor), 0);
      }
      // World → sensor at time t is R0ᵀ·Rz(ψ)ᵀ.
      const double psi = platter.angle_deg * kRadPerDeg;
      const double c = std::cos(psi), sn = std::sin(psi);
      const Eigen::Vector3d rotated(c * field_world.x() + sn * field_world.y(),
                                    -sn * field_world.x() + c * field_world.y(), field_world.z());
      s.mag = config_.mag_soft_iron * (world_to_sensor0_ * rotated) + config_.mag_offset_ut;
      for (int i = 0; i < 3; ++i)
        s.mag[i] = quantised(s.mag[i] + config_.mag_noise_ut * rng_.normal(), config_.mag_lsb_ut,
                             HUGE_VAL);
    }
    if (config_.temp) s.temp_c = temp_c;
  }
  if (config_.realtime && n > 0) {
    const auto due = wall_start_ + std::chrono::duration<double>(static_cast<double>(emitted_) *
                                                                 dt / config_.speed);
    std::this_thread::sleep_until(
        std::chrono::time_point_cast<std::chrono::steady_clock::duration>(due));
  }
  return ReadResult{.samples = n, .step_ended = n == 0};
}

}  // namespace gyrocal
