#include "io/logs/ros_messages.hpp"

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

namespace gyrocal {

namespace {

enum class Serialization { kRos1, kCdr };

// Reads a message's fields in order. ROS 1: packed, little-endian. CDR (ROS 2): a 4-byte
// encapsulation header (0x00 0x01 little-endian, 0x00 0x00 big-endian), then each primitive
// aligned to its size from the header's end. Once past the end, every read fails.
class MessageReader {
 public:
  MessageReader(std::string_view data, Serialization serialization)
      : data_(data), cdr_(serialization == Serialization::kCdr) {
    if (!cdr_) return;
    if (data.size() < 4 || data[0] != 0 || (data[1] != 0 && data[1] != 1)) {
      ok_ = false;
      return;
    }
    little_ = data[1] == 1;
    pos_ = 4;
  }
  bool ok() const { return ok_; }

  uint64_t integer(size_t width) {
    if (cdr_ && (pos_ - 4) % width) skip(width - (pos_ - 4) % width);
    if (!ok_ || width > data_.size() - pos_) {
      ok_ = false;
      return 0;
    }
    uint64_t v = 0;
    for (size_t i = 0; i < width; ++i) {
      const uint64_t byte = static_cast<unsigned char>(data_[pos_ + i]);
      v |= byte << (8 * (little_ ? i : width - 1 - i));
    }
    pos_ += width;
    return v;
  }
  double float64() { return std::bit_cast<double>(integer(8)); }
  Eigen::Vector3d vector3() {
    const double x = float64(), y = float64(), z = float64();
    return {x, y, z};
  }
  void skip(size_t bytes) {
    if (!ok_ || bytes > data_.size() - pos_) {
      ok_ = false;
      return;
    }
    pos_ += bytes;
  }
  // std_msgs/Header: ROS 1's seq, stamp (sec, nsec) and frame_id; ROS 2's stamp (int32 sec,
  // uint32 nanosec) and frame_id, whose length counts its closing NUL.
  double header() {
    if (!cdr_) (void)integer(4);
    const uint64_t sec = integer(4), nsec = integer(4);
    skip(integer(4));
    const double seconds =
        cdr_ ? static_cast<double>(static_cast<int32_t>(sec)) : static_cast<double>(sec);
    return seconds + static_cast<double>(nsec) * 1e-9;
  }

 private:
  std::string_view data_;
  size_t pos_ = 0;
  bool cdr_ = false, ok_ = true, little_ = true;
};

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The fields after the header, the same in both serializations.
std::optional<RosImu> imu_of(MessageReader r) {
  RosImu m;
  m.stamp_s = r.header();
  for (int i = 0; i < 4 + 9; ++i) (void)r.float64();  // orientation and its covariance
  m.gyro_rad_s = r.vector3();
  const double gyro_cov = r.float64();
  for (int i = 0; i < 8; ++i) (void)r.float64();
  m.accel_mps2 = r.vector3();
  const double accel_cov = r.float64();
  for (int i = 0; i < 8; ++i) (void)r.float64();
  if (!r.ok()) return std::nullopt;
  if (gyro_cov == -1) m.gyro_rad_s.setConstant(kNaN);
  if (accel_cov == -1) m.accel_mps2.setConstant(kNaN);
  return m;
}

std::optional<RosMagneticField> magnetic_field_of(MessageReader r) {
  RosMagneticField m;
  m.stamp_s = r.header();
  m.field_t = r.vector3();
  for (int i = 0; i < 9; ++i) (void)r.float64();
  if (!r.ok()) return std::nullopt;
  return m;
}

// Writes CDR as MessageReader reads it: little-endian, each primitive aligned to its size from
// the end of the encapsulation header.
class CdrWriter {
 public:
  CdrWriter() : out_("\0\1\0\0", 4) {}
  void integer(uint64_t v, size_t width) {
    while ((out_.size() - 4) % width) out_ += '\0';
    for (size_t i = 0; i < width; ++i) out_ += static_cast<char>((v >> (8 * i)) & 0xFF);
  }
  void float64(double v) { integer(std::bit_cast<uint64_t>(v), 8); }
  // std_msgs/Header: stamp (int32 sec, uint32 nanosec) and frame_id, its length counting the
  // closing NUL.
  void header(double stamp_s, std::string_view frame_id) {
    const double whole = std::floor(stamp_s);
    auto nanosec = static_cast<int64_t>(std::llround((stamp_s - whole) * 1e9));
    auto sec = static_cast<int64_t>(whole);
    if (nanosec >= 1'000'000'000) {
      nanosec -= 1'000'000'000;
      ++sec;
    }
    integer(static_cast<uint32_t>(static_cast<int32_t>(sec)), 4);
    integer(static_cast<uint64_t>(nanosec), 4);
    integer(frame_id.size() + 1, 4);
    out_.append(frame_id);
    out_ += '\0';
  }
  // A vector and its covariance: absent (NaN) as sensor_msgs says, −1 first, values 0.
  void reading(const Eigen::Vector3d& v) {
    const bool present = v.allFinite();
    for (int i = 0; i < 3; ++i) float64(present ? v[i] : 0.0);
    float64(present ? 0.0 : -1.0);
    for (int i = 0; i < 8; ++i) float64(0);
  }
  std::string take() { return std::move(out_); }

 private:
  std::string out_;
};

std::optional<RosTemperature> temperature_of(MessageReader r) {
  RosTemperature m;
  m.stamp_s = r.header();
  m.temperature_c = r.float64();
  (void)r.float64();  // its variance
  if (!r.ok()) return std::nullopt;
  return m;
}

}  // namespace

std::string ros2_imu_bytes(const RosImu& m, std::string_view frame_id) {
  CdrWriter w;
  w.header(m.stamp_s, frame_id);
  for (double q : {0.0, 0.0, 0.0, 1.0}) w.float64(q);
  w.float64(-1);  // no orientation
  for (int i = 0; i < 8; ++i) w.float64(0);
  w.reading(m.gyro_rad_s);
  w.reading(m.accel_mps2);
  return w.take();
}

std::string ros2_magnetic_field_bytes(const RosMagneticField& m, std::string_view frame_id) {
  CdrWriter w;
  w.header(m.stamp_s, frame_id);
  w.reading(m.field_t);
  return w.take();
}

std::string ros2_temperature_bytes(const RosTemperature& m, std::string_view frame_id) {
  CdrWriter w;
  w.header(m.stamp_s, frame_id);
  w.float64(m.temperature_c);
  w.float64(0);  // variance unknown
  return w.take();
}

std::optional<RosTemperature> ros1_temperature(std::string_view data) {
  return temperature_of(MessageReader(data, Serialization::kRos1));
}

std::optional<RosTemperature> ros2_temperature(std::string_view data) {
  return temperature_of(MessageReader(data, Serialization::kCdr));
}

std::optional<RosImu> ros1_imu(std::string_view data) {
  return imu_of(MessageReader(data, Serialization::kRos1));
}

std::optional<RosMagneticField> ros1_magnetic_field(std::string_view data) {
  return magnetic_field_of(MessageReader(data, Serialization::kRos1));
}

std::optional<RosImu> ros2_imu(std::string_view data) {
  return imu_of(MessageReader(data, Serialization::kCdr));
}

std::optional<RosMagneticField> ros2_magnetic_field(std::string_view data) {
  return magnetic_field_of(MessageReader(data, Serialization::kCdr));
}

}  // namespace gyrocal
