// The compressions the logs' chunks use: a ROS 1 bag's bz2 and lz4, an MCAP's zstd and lz4
// (an LZ4 frame in both), through Debian's libbz2, liblz4 and libzstd.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "core/base/result.hpp"

namespace gyrocal {

enum class ChunkCompression { kNone, kBz2, kLz4, kZstd };

// A chunk's records from `data`, which must decompress to exactly `size` bytes; an error that
// says which compression failed (the caller names the chunk).
Result<std::string> decompress_chunk(ChunkCompression compression, std::string_view data,
                                     uint64_t size);

}  // namespace gyrocal
