// A ULog file written byte by byte as the format's specification lays it out (PX4's "ULog File
// Format"): the tests' own logs, with the edge cases a real one may have (appended data,
// dropouts, a damaged stretch, a cut-off end).
#pragma once

#include <array>
#include <cstdint>
#include <cstring>
#include <string>

namespace gyrocal::testing {

class ULogWriter {
 public:
  // Version 1 starts with the flag bits (`incompat0`: its first incompatible-flags byte).
  explicit ULogWriter(int version = 1, uint8_t incompat0 = 0) {
    bytes_ = std::string("ULog\x01\x12\x35", 7);
    bytes_ += static_cast<char>(version);
    bytes_ += le(1000000, 8);  // logging started at 1 s
    if (version >= 1) {
      std::string flags(40, '\0');
      flags[8] = static_cast<char>(incompat0);
      flags_at_ = bytes_.size() + 3;
      message('B', flags);
    }
  }

  static std::string le(uint64_t v, size_t width) {
    std::string out;
    for (size_t i = 0; i < width; ++i) out += static_cast<char>((v >> (8 * i)) & 0xFF);
    return out;
  }
  static std::string f32(float v) {
    uint32_t bits;
    std::memcpy(&bits, &v, 4);
    return le(bits, 4);
  }

  ULogWriter& message(char type, const std::string& payload) {
    bytes_ += le(payload.size(), 2);
    bytes_ += type;
    bytes_ += payload;
    return *this;
  }
  ULogWriter& format(const std::string& text) { return message('F', text); }
  ULogWriter& info(const std::string& key, const std::string& value) {
    return message('I', le(key.size(), 1) + key + value);
  }
  ULogWriter& add(uint8_t multi_id, uint16_t msg_id, const std::string& name) {
    return message('A', le(multi_id, 1) + le(msg_id, 2) + name);
  }
  ULogWriter& data(uint16_t msg_id, const std::string& payload) {
    return message('D', le(msg_id, 2) + payload);
  }
  ULogWriter& dropout(uint16_t ms) { return message('O', le(ms, 2)); }
  ULogWriter& sync() { return message('S', std::string("\x2F\x73\x13\x20\x25\x0C\xBB\x12", 8)); }
  ULogWriter& raw(const std::string& bytes) {
    bytes_ += bytes;
    return *this;
  }
  // Marks data appended from here on (the flag bits' offset `index`, and DATA_APPENDED).
  ULogWriter& append_here(size_t index) {
    bytes_[flags_at_ + 8] = static_cast<char>(bytes_[flags_at_ + 8] | 1);
    const std::string at = le(bytes_.size(), 8);
    bytes_.replace(flags_at_ + 16 + 8 * index, 8, at);
    return *this;
  }
  size_t size() const { return bytes_.size(); }
  const std::string& bytes() const { return bytes_; }

 private:
  std::string bytes_;
  size_t flags_at_ = 0;
};

}  // namespace gyrocal::testing
