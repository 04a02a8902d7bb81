// The IMU messages of ROS, sensor_msgs/Imu and sensor_msgs/MagneticField, in their SI units:
// as ROS 1 serializes them (little-endian, packed, strings with a 32-bit length), and as ROS 2
// does (CDR: an encapsulation header saying the byte order, each field aligned to its size).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string_view>

namespace gyrocal {

struct RosImu {
  double stamp_s = 0;  // the header's stamp (0: none set)
  // A reading whose covariance's first element is −1 is absent, as sensor_msgs/Imu says:
  // NaN then.
  Eigen::Vector3d gyro_rad_s = Eigen::Vector3d::Zero();
  Eigen::Vector3d accel_mps2 = Eigen::Vector3d::Zero();
};

struct RosMagneticField {
  double stamp_s = 0;
  Eigen::Vector3d field_t = Eigen::Vector3d::Zero();  // tesla
};

// None when the bytes are too short for the message.
std::optional<RosImu> ros1_imu(std::string_view data);
std::optional<RosMagneticField> ros1_magnetic_field(std::string_view data);
std::optional<RosImu> ros2_imu(std::string_view data);
std::optional<RosMagneticField> ros2_magnetic_field(std::string_view data);

}  // namespace gyrocal
