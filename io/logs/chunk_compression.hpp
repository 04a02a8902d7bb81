// The compressions the logs' chunks use: a ROS 1 bag's bz2 and lz4, an MCAP's zstd and lz4
// (an LZ4 frame in both), through Debian's libbz2, liblz4 and libzstd.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "core/base/result.hpp"

namespace gyrocal {

enum class ChunkCompression { kNone, kBz2, kLz4, kZstd };

// Where chunks decompress, one after the other: its memory taken once and reused, since a
// log's thousands of chunks, each in fresh memory, would cost the kernel more to zero than
// the decompression itself.
class ChunkBuffer {
 public:
  // Room for `size` bytes, their values undefined.
  char* room(size_t size);

 private:
  std::unique_ptr<char[]> data_;
  size_t capacity_ = 0;
};

// A chunk's records from `data`, which must decompress to exactly `size` bytes: `data` itself
// when uncompressed, else a view of `buffer`, valid until its next use; an error that says
// which compression failed (the caller names the chunk).
Result<std::string_view> decompress_chunk(ChunkCompression compression, std::string_view data,
                                          uint64_t size, ChunkBuffer& buffer);

}  // namespace gyrocal
