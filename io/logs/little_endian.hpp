// An unsigned little-endian integer of `width` bytes (at most 8) at `at` in `bytes`, as ULog,
// ROS 1 bags and MCAP store theirs; the caller has checked that the bytes are there.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace gyrocal {

inline uint64_t little_endian(std::string_view bytes, size_t at, size_t width) {
  uint64_t v = 0;
  for (size_t i = 0; i < width; ++i)
    v |= uint64_t{static_cast<unsigned char>(bytes[at + i])} << (8 * i);
  return v;
}

}  // namespace gyrocal
