// A ROS 1 bag (format 2.0) written record by record as wiki.ros.org/Bags/Format/2.0 lays it
// out, with sensor_msgs/Imu and sensor_msgs/MagneticField serialized as ROS 1 does: the tests'
// own bags, chunks uncompressed, bz2 or lz4, a recording cut off where asked.
#pragma once

#include <bzlib.h>
#include <lz4frame.h>

#include <cstdint>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

namespace gyrocal::testing {

class Ros1BagWriter {
 public:
  static std::string le(uint64_t v, size_t width) {
    std::string out;
    for (size_t i = 0; i < width; ++i) out += static_cast<char>((v >> (8 * i)) & 0xFF);
    return out;
  }
  static std::string f64(double v) {
    uint64_t bits;
    std::memcpy(&bits, &v, 8);
    return le(bits, 8);
  }
  static std::string fields(const std::vector<std::pair<std::string, std::string>>& f) {
    std::string out;
    for (const auto& [name, value] : f)
      out += le(name.size() + 1 + value.size(), 4) + name + "=" + value;
    return out;
  }
  static std::string record(const std::vector<std::pair<std::string, std::string>>& header,
                            const std::string& data) {
    const std::string h = fields(header);
    return le(h.size(), 4) + h + le(data.size(), 4) + data;
  }

  // std_msgs/Header, then the message's fields.
  static std::string header(uint32_t seq, double stamp_s, const std::string& frame) {
    const auto sec = static_cast<uint32_t>(stamp_s);
    const auto nsec = static_cast<uint32_t>((stamp_s - sec) * 1e9 + 0.5);
    return le(seq, 4) + le(sec, 4) + le(nsec, 4) + le(frame.size(), 4) + frame;
  }
  static std::string imu(uint32_t seq, double stamp_s, const double gyro[3], const double accel[3],
                         double gyro_cov0 = 0) {
    std::string m = header(seq, stamp_s, "imu");
    for (double q : {0.0, 0.0, 0.0, 1.0}) m += f64(q);
    for (int i = 0; i < 9; ++i) m += f64(-1);  // no orientation
    for (int i = 0; i < 3; ++i) m += f64(gyro[i]);
    for (int i = 0; i < 9; ++i) m += f64(i == 0 ? gyro_cov0 : 0);
    for (int i = 0; i < 3; ++i) m += f64(accel[i]);
    for (int i = 0; i < 9; ++i) m += f64(0);
    return m;
  }
  static std::string magnetic_field(uint32_t seq, double stamp_s, const double field_t[3]) {
    std::string m = header(seq, stamp_s, "mag");
    for (int i = 0; i < 3; ++i) m += f64(field_t[i]);
    for (int i = 0; i < 9; ++i) m += f64(0);
    return m;
  }

  Ros1BagWriter() { bytes_ = "#ROSBAG V2.0\n"; }

  void connection(uint32_t id, const std::string& topic, const std::string& type) {
    chunk_ += record({{"op", std::string(1, '\x07')}, {"conn", le(id, 4)}, {"topic", topic}},
                     fields({{"topic", topic}, {"type", type}, {"md5sum", "0"}}));
  }
  void message(uint32_t id, double time_s, const std::string& data) {
    const auto sec = static_cast<uint32_t>(time_s);
    const auto nsec = static_cast<uint32_t>((time_s - sec) * 1e9 + 0.5);
    chunk_ += record(
        {{"op", std::string(1, '\x02')}, {"conn", le(id, 4)}, {"time", le(sec, 4) + le(nsec, 4)}},
        data);
  }
  // Ends the chunk in hand: "none", "bz2" or "lz4".
  void end_chunk(const std::string& compression) {
    std::string data = chunk_;
    if (compression == "bz2") {
      std::string out(chunk_.size() + chunk_.size() / 100 + 600, '\0');
      auto length = static_cast<unsigned int>(out.size());
      BZ2_bzBuffToBuffCompress(out.data(), &length, chunk_.data(),
                               static_cast<unsigned int>(chunk_.size()), 9, 0, 0);
      out.resize(length);
      data = out;
    } else if (compression == "lz4") {  // as roslz4 writes it: an LZ4 frame
      std::string out(LZ4F_compressFrameBound(chunk_.size(), nullptr), '\0');
      out.resize(LZ4F_compressFrame(out.data(), out.size(), chunk_.data(), chunk_.size(), nullptr));
      data = out;
    }
    bytes_ += record({{"op", std::string(1, '\x05')},
                      {"compression", compression},
                      {"size", le(chunk_.size(), 4)}},
                     data);
    chunk_.clear();
  }
  const std::string& bytes() const { return bytes_; }

 private:
  std::string bytes_, chunk_;
};

}  // namespace gyrocal::testing
