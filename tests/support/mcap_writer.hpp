// An MCAP file written record by record as mcap.dev/spec lays it out, with ROS 2's
// sensor_msgs/msg/Imu and MagneticField in CDR (either byte order): the tests' own bags,
// chunks uncompressed, zstd or lz4, a recording cut off where asked.
#pragma once

#include <lz4frame.h>
#include <zlib.h>
#include <zstd.h>

#include <cstdint>
#include <cstring>
#include <string>

namespace gyrocal::testing {

class McapWriter {
 public:
  static std::string le(uint64_t v, size_t width) {
    std::string out;
    for (size_t i = 0; i < width; ++i) out += static_cast<char>((v >> (8 * i)) & 0xFF);
    return out;
  }
  static std::string str(const std::string& s) { return le(s.size(), 4) + s; }

  // CDR: the encapsulation header, then each field aligned to its size from the header's end.
  class Cdr {
   public:
    explicit Cdr(bool little) : little_(little) {
      out_ = std::string("\0", 1) + (little ? '\1' : '\0') + std::string(2, '\0');
    }
    Cdr& integer(uint64_t v, size_t width) {
      while ((out_.size() - 4) % width) out_ += '\0';
      for (size_t i = 0; i < width; ++i)
        out_ += static_cast<char>((v >> (8 * (little_ ? i : width - 1 - i))) & 0xFF);
      return *this;
    }
    Cdr& f64(double v) {
      uint64_t bits;
      std::memcpy(&bits, &v, 8);
      return integer(bits, 8);
    }
    Cdr& header(double stamp_s, const std::string& frame) {
      const auto sec = static_cast<uint32_t>(stamp_s);
      integer(sec, 4).integer(static_cast<uint32_t>((stamp_s - sec) * 1e9 + 0.5), 4);
      integer(frame.size() + 1, 4);
      out_ += frame + '\0';
      return *this;
    }
    const std::string& bytes() const { return out_; }

   private:
    bool little_;
    std::string out_;
  };

  static std::string imu(bool little, double stamp_s, const double gyro[3], const double accel[3]) {
    Cdr c(little);
    c.header(stamp_s, "imu");
    for (double q : {0.0, 0.0, 0.0, 1.0}) c.f64(q);
    for (int i = 0; i < 9; ++i) c.f64(-1);
    for (int i = 0; i < 3; ++i) c.f64(gyro[i]);
    for (int i = 0; i < 9; ++i) c.f64(0);
    for (int i = 0; i < 3; ++i) c.f64(accel[i]);
    for (int i = 0; i < 9; ++i) c.f64(0);
    return c.bytes();
  }
  static std::string magnetic_field(bool little, double stamp_s, const double field_t[3]) {
    Cdr c(little);
    c.header(stamp_s, "mag");
    for (int i = 0; i < 3; ++i) c.f64(field_t[i]);
    for (int i = 0; i < 9; ++i) c.f64(0);
    return c.bytes();
  }

  McapWriter() {
    bytes_ = std::string("\x89MCAP0\r\n", 8);
    bytes_ += record(0x01, str("ros2") + str("gyrocal tests"));
  }
  static std::string record(uint8_t op, const std::string& body) {
    return std::string(1, static_cast<char>(op)) + le(body.size(), 8) + body;
  }
  void schema(uint16_t id, const std::string& name) {
    chunk_ += record(0x03, le(id, 2) + str(name) + str("ros2msg") + str(""));
  }
  void channel(uint16_t id, uint16_t schema, const std::string& topic) {
    chunk_ += record(0x04, le(id, 2) + le(schema, 2) + str(topic) + str("cdr") + le(0, 4));
  }
  void message(uint16_t channel, uint64_t log_ns, const std::string& data) {
    chunk_ += record(0x05, le(channel, 2) + le(0, 4) + le(log_ns, 8) + le(log_ns, 8) + data);
  }
  // Ends the chunk in hand: "", "zstd" or "lz4"; its records' CRC-32 computed with `crc`, else
  // `crc_value` written as it is (0: none).
  void end_chunk(const std::string& compression, bool crc = false, uint32_t crc_value = 0) {
    if (crc)
      crc_value = static_cast<uint32_t>(crc32(0, reinterpret_cast<const Bytef*>(chunk_.data()),
                                              static_cast<uInt>(chunk_.size())));
    std::string data = chunk_;
    if (compression == "zstd") {
      std::string out(ZSTD_compressBound(chunk_.size()), '\0');
      out.resize(ZSTD_compress(out.data(), out.size(), chunk_.data(), chunk_.size(), 3));
      data = out;
    } else if (compression == "lz4") {
      std::string out(LZ4F_compressFrameBound(chunk_.size(), nullptr), '\0');
      out.resize(LZ4F_compressFrame(out.data(), out.size(), chunk_.data(), chunk_.size(), nullptr));
      data = out;
    }
    bytes_ += record(0x06, le(0, 8) + le(0, 8) + le(chunk_.size(), 8) + le(crc_value, 4) +
                               str(compression) + le(data.size(), 8) + data);
    chunk_.clear();
  }
  // The data end, a footer and the closing magic, as a finished recording has.
  void finish() {
    bytes_ += record(0x0F, le(0, 4));
    bytes_ += record(0x02, le(0, 8) + le(0, 8) + le(0, 4));
    bytes_ += std::string("\x89MCAP0\r\n", 8);
  }
  const std::string& bytes() const { return bytes_; }

 private:
  std::string bytes_, chunk_;
};

}  // namespace gyrocal::testing
