// One log read as one recording of the IMU: the gyro's topic, with the accelerometer's and
// the magnetometer's readings from their own topics where the log keeps them apart (PX4's
// sensor_accel, ROS's MagneticField), each reading placed on the first gyro sample at or after
// it, as a group read at its own rate (core/base/sample.hpp). The `log:` source's input.
#pragma once

#include <string>
#include <vector>

#include "core/base/result.hpp"
#include "core/base/sample.hpp"

namespace gyrocal {

// Which topics to read; empty: the one the log has (an error naming them when it has several).
// `mag_topic` "none" leaves the magnetometer out.
struct LogTopics {
  std::string gyro, accel, mag;
};

struct LogRecording {
  std::vector<Sample> samples;  // in time order
  Channels channels;
  std::vector<std::string> topics;  // those read: "/imu/data_raw", "/imu/mag"
  std::vector<std::string> notes;   // the reader's, and readings left without a gyro sample
};

// `option_of` names how the caller chooses a topic in errors: "topic=" for a source spec.
Result<LogRecording> read_log_recording(const std::string& path, const LogTopics& topics,
                                        const std::string& option_prefix);

}  // namespace gyrocal
