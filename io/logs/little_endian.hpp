// An unsigned little-endian integer of `width` bytes (at most 8) at `at` in `bytes`, as ULog,
// ROS 1 bags and MCAP store theirs; the caller has checked that the bytes are there.
#pragma once

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string_view>

namespace gyrocal {

inline uint64_t little_endian(std::string_view bytes, size_t at, size_t width) {
  if constexpr (std::endian::native == std::endian::little) {
    // The widths the formats use, each one load (a log's every field goes through here).
    const char* p = bytes.data() + at;
    switch (width) {
      case 1:
        return static_cast<unsigned char>(*p);
      case 2: {
        uint16_t v;
        std::memcpy(&v, p, 2);
        return v;
      }
      case 4: {
        uint32_t v;
        std::memcpy(&v, p, 4);
        return v;
      }
      case 8: {
        uint64_t v;
        std::memcpy(&v, p, 8);
        return v;
      }
      default:
        break;
    }
  }
  uint64_t v = 0;
  for (size_t i = 0; i < width; ++i)
    v |= uint64_t{static_cast<unsigned char>(bytes[at + i])} << (8 * i);
  return v;
}

}  // namespace gyrocal
