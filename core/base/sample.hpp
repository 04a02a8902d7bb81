// One reading of the IMU as every source delivers it. Units are in the names; channels that a
// source does not have are flagged off in its Channels and their values are unspecified.
#pragma once

#include <Eigen/Core>

namespace gyrocal {

struct Channels {
  bool accel = false;  // ax, ay, az in g
  bool mag = false;    // mx, my, mz in any unit (only directions and frequencies are used)
  bool temp = false;   // °C
};

struct Sample {
  double t_s = 0;
  Eigen::Vector3d gyro_dps = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_g = Eigen::Vector3d::Zero();
  Eigen::Vector3d mag = Eigen::Vector3d::Zero();
  double temp_c = 0;
};

}  // namespace gyrocal
