// The IMU messages of ROS, sensor_msgs/Imu, MagneticField and Temperature, in their units:
// as ROS 1 serializes them (little-endian, packed, strings with a 32-bit length), and as ROS 2
// does (CDR: an encapsulation header saying the byte order, each field aligned to its size).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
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

struct RosTemperature {
  double stamp_s = 0;
  double temperature_c = 0;
};

// None when the bytes are too short for the message.
std::optional<RosImu> ros1_imu(std::string_view data);
std::optional<RosMagneticField> ros1_magnetic_field(std::string_view data);
std::optional<RosImu> ros2_imu(std::string_view data);
std::optional<RosMagneticField> ros2_magnetic_field(std::string_view data);
// sensor_msgs/Temperature: °C.
std::optional<RosTemperature> ros1_temperature(std::string_view data);
std::optional<RosTemperature> ros2_temperature(std::string_view data);

// The same two messages as ROS 2 writes them (CDR, little-endian), for a recording gyrocal
// writes (record --format mcap). A reading that is NaN is written absent: its covariance's
// first element −1, its values 0. The orientation is always absent.
std::string ros2_imu_bytes(const RosImu& m, std::string_view frame_id);
std::string ros2_magnetic_field_bytes(const RosMagneticField& m, std::string_view frame_id);
std::string ros2_temperature_bytes(const RosTemperature& m, std::string_view frame_id);

}  // namespace gyrocal
