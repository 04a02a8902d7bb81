// The accelerometer's static window of one step: the seconds with the cube still and the
// platter stopped, where the specific force is gravity alone (docs/checks.md). A static step is
// still throughout; a rotating one from its first sample until the operator starts the platter,
// less the last kSpinUpMarginS before the first sample that turns (the hand on the platter, and
// the spin-up's tangential pull, α·r: 0.02 g at 5 cm for a platter at speed in a second).
// "Turns": the rate moves kTurningFraction of the step's rate away from the window's first
// samples' (a gyro's bias is no rate), or is beyond the stopped fraction outright (a platter
// turning from the start: no window). Fed every sample of the step, bounded memory.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdint>
#include <deque>
#include <optional>

#include "core/base/sample.hpp"
#include "core/checks/capture_stats.hpp"

namespace gyrocal {

struct StaticWindow {
  int64_t n = 0;
  double duration_s = 0;
  double t_s = 0;  // its middle, on the samples' clock
  Eigen::Vector3d accel_mean_g = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_sem_g = Eigen::Vector3d::Zero();  // blocking SEM (capture_stats.hpp)
  Eigen::Vector3d gyro_mean_dps = Eigen::Vector3d::Zero();
  // The magnetometer's standard deviation per axis: the platter still, the field is constant
  // and this is the readings' noise (zero without a magnetometer).
  Eigen::Vector3d mag_std = Eigen::Vector3d::Zero();
  // The samples' mean temperature (what a source without the channel gives: its placeholder):
  // the accelerometer's bias against temperature. None in a session stored before it was kept.
  std::optional<double> temp_c;
};

class StaticWindowCollector {
 public:
  static constexpr double kSpinUpMarginS = 0.25;
  // Fewer samples than this are no window: their standard error cannot be told.
  static constexpr int64_t kMinSamples = 16;
  static constexpr double kTurningFraction = 0.05;

  // `expected_rate_dps`: the step's rate; `stopped_fraction`: CheckThresholds'
  // stopped_rate_fraction. A static step never ends its window.
  StaticWindowCollector(bool rotating, double expected_rate_dps, double stopped_fraction)
      : rotating_(rotating),
        stopped_dps_(stopped_fraction * std::abs(expected_rate_dps)),
        turning_dps_(kTurningFraction * std::abs(expected_rate_dps)) {}
  void add(const Sample& s);
  // Still collecting: nothing has turned yet.
  bool open() const { return open_; }
  // The seconds collected so far (the margin held back included).
  double seconds() const { return started_ ? last_t_s_ - first_t_s_ : 0.0; }
  // The window, with what is held back counted when it is still open (a static step's end).
  std::optional<StaticWindow> window() const;

 private:
  void use(const Sample& s);

  bool turns(const Sample& s);

  bool rotating_;
  double stopped_dps_, turning_dps_;
  Eigen::Vector3d baseline_sum_dps_ = Eigen::Vector3d::Zero();  // the first kMinSamples' rate
  int64_t baseline_n_ = 0;
  bool open_ = true, started_ = false;
  double first_t_s_ = 0, last_t_s_ = 0, first_used_t_s_ = 0, last_used_t_s_ = 0;
  std::array<BlockingSem, 3> accel_;
  Eigen::Vector3d gyro_sum_ = Eigen::Vector3d::Zero();
  double temp_sum_c_ = 0;
  // The magnetometer's running mean and sum of squared deviations (Welford).
  Eigen::Vector3d mag_mean_ = Eigen::Vector3d::Zero(), mag_m2_ = Eigen::Vector3d::Zero();
  int64_t used_ = 0;
  std::deque<Sample> margin_;  // the last kSpinUpMarginS, not used until older
};

}  // namespace gyrocal
