// Source `sim`: a turntable bench in software. It follows the plan's steps: for each it places
// a virtual cube (the step's pose, plus a random placement error and any tilt fault), turns the
// platter (speed error, drift, motor ripple) and reports what an IMU with the configured truth
// would: gyro through K·T⁻¹ with bias (random walk, temperature drift), white noise,
// quantisation, saturation and the optional float→int fault; gravity on the accelerometer;
// the Earth's field turning on the magnetometer. Each step is a pure function of the seed and
// the step's place in the plan, so a resumed run simulates exactly what an unbroken one would.
#pragma once

#include <Eigen/Geometry>
#include <chrono>
#include <optional>

#include "core/base/random.hpp"
#include "io/sources/sim_config.hpp"
#include "io/sources/source.hpp"

namespace gyrocal {

class SimSource final : public Source {
 public:
  SimSource(SimConfig config, std::string spec);

  std::string spec() const override { return spec_; }
  Status preflight(const Plan&) override { return ok_status(); }
  Status begin_step(const Plan& plan, const Step& step) override;
  Result<ReadResult> read(std::span<Sample> out, std::chrono::milliseconds timeout) override;
  // The operator's handling between two steps: the platter spun down (after a rotating step),
  // the cube lifted, turned by hand onto its next pose and set down, over the bench's setup_s.
  bool begin_handling(const Plan& plan, const Step& next) override;
  Channels channels() const override { return {config_.accel, config_.mag, config_.temp}; }
  double nominal_rate_hz() const override { return config_.rate_hz; }
  double full_scale_dps() const override { return config_.full_scale_dps; }
  SourceTraits traits() const override { return {}; }
  // The simulated unit: "sim" (the default unit, whatever the seed's noise), or the preset's
  // unit its seed draws, "sim:imu=mpu6050,seed=3"; a config file's unit names the file.
  std::string identity() const override;

  const SimConfig& config() const { return config_; }
  // The true platter rate about up (°/s) and its angle (°, about up from the step's start
  // pose) at step time t, both from one evaluation of the ripple's phase.
  struct Platter {
    double rate_dps, angle_deg;
  };
  Platter platter_at(double t_s) const;
  const Eigen::Vector3d& true_up() const { return up_true_; }
  bool shared_clock() const override { return true; }

 private:
  struct BiasWalkEnds {
    Eigen::Vector3d start = Eigen::Vector3d::Zero(), end = Eigen::Vector3d::Zero();
  };
  BiasWalkEnds bias_walk_ends(const Plan& plan, size_t index) const;
  double lead_s(const Plan& plan, const Step& step) const;
  int64_t samples_in(const Plan& plan, const Step& step) const;
  void advance_bias_walk(double t_s, double dt_s);
  double disturbance(double t_s, bool integral) const;
  double measure_axis(double x) const;
  size_t read_handling(std::span<Sample> out, size_t limit);

  // Between two steps (begin_handling): where the cube is and how it moves.
  struct Handling {
    double start_s = 0;             // bench time of its first sample
    double spin_down_s = 0;         // the platter slowing from rate_dps to a stop
    double rate_dps = 0;            // the platter's rate when the step before it ended
    double angle_deg = 0;           // its angle then
    double lift_s = 0, move_s = 0;  // when the hand lifts the cube, and for how long
    Eigen::Vector3d up = Eigen::Vector3d::UnitZ();  // the step before's up, in the sensor
    Eigen::Matrix3d world_to_sensor0 = Eigen::Matrix3d::Identity();  // its R0ᵀ
    Eigen::Quaterniond from, to;                      // sensor → world, set down and picked up
    Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  // the turn between them, sensor frame
    double turn_rad = 0;
    Eigen::Vector3d bias_from = Eigen::Vector3d::Zero(), bias_to = Eigen::Vector3d::Zero();
  };
  std::optional<Handling> handling_;

  SimConfig config_;
  std::string spec_;
  Random rng_{1};
  Eigen::Matrix3d sensitivity_;
  // Per step.
  int64_t total_ = 0, emitted_ = 0;
  double step_start_s_ = 0;  // bench time at the step's first sample (0: the first step's)
  double rate_sign_ = 0;     // −1 cw, +1 ccw, 0 static
  double omega_dps_ = 0;     // true mean platter speed
  double ripple_phase_ = 0, cos_ripple_phase0_ = 1;
  double phase0_deg_ = 0;
  double stopped_s_ = 0, spin_up_s_ = 0;  // the platter stopped, then spinning up, at the start
  Eigen::Vector3d up_true_ = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d outward_ = Eigen::Vector3d::UnitX();  // from the axis to the IMU, ⊥ up_true_
  Eigen::Vector3d motor_field_world_ = Eigen::Vector3d::Zero();  // the motor's, at this placement
  double motor_rotor_phase_ = 0;
  Eigen::Matrix3d world_to_sensor0_ = Eigen::Matrix3d::Identity();  // R0ᵀ
  Eigen::Vector3d bias_walk_ = Eigen::Vector3d::Zero();             // W at the next sample
  Eigen::Vector3d bias_walk_end_ = Eigen::Vector3d::Zero();         // W at the step's end
  std::chrono::steady_clock::time_point wall_start_;
};

}  // namespace gyrocal
