// One log read as one recording of the IMU: the gyro's topic, with the accelerometer's, the
// magnetometer's and the temperature's readings from their own topics where the log keeps
// them apart (PX4's sensor_accel, ROS's MagneticField and Temperature), each reading placed on
// the first gyro sample at or after it, as a group read at its own rate (core/base/sample.hpp).
// The `log:` source's input, and a replay's step logs'.
#pragma once

#include <string>
#include <vector>

#include "core/base/result.hpp"
#include "core/base/sample.hpp"

namespace gyrocal {

// Which topics to read; empty: the one the log has (an error naming them when it has several;
// for the temperature, none is read then, with a note). "none" leaves a group out.
struct LogTopics {
  std::string gyro, accel, mag, temp;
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
