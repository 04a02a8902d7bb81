#include "io/logs/chunk_compression.hpp"

#include <bzlib.h>
#include <fmt/format.h>
#include <lz4frame.h>
#include <zstd.h>

namespace gyrocal {

namespace {

// A chunk that claims more than this is damaged: no recorder writes chunks of a gigabyte, and
// none that a compressor shrank 65536-fold (IMU samples shrink three- to tenfold). Checked
// before the records' memory is taken.
constexpr uint64_t kMaxChunkBytes = uint64_t{1} << 30;
constexpr uint64_t kMaxRatio = 65536;

Result<std::string_view> lz4_frame(std::string_view data, uint64_t size, char* out) {
  LZ4F_dctx* ctx = nullptr;
  if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION)))
    return Error{ErrorCode::kIo, "lz4: no decompression context"};
  size_t written = 0, read = 0, hint = 1;
  while (hint != 0 && read < data.size() && written < size) {
    size_t out_size = size - written, in_size = data.size() - read;
    hint = LZ4F_decompress(ctx, out + written, &out_size, data.data() + read, &in_size, nullptr);
    if (LZ4F_isError(hint) || (out_size == 0 && in_size == 0)) break;
    written += out_size;
    read += in_size;
  }
  LZ4F_freeDecompressionContext(ctx);
  if (LZ4F_isError(hint) || written != size) return bad_input("an lz4 chunk does not decompress");
  return std::string_view(out, size);
}

}  // namespace

char* ChunkBuffer::room(size_t size) {
  if (size > capacity_) {
    data_.reset(new char[size]);
    capacity_ = size;
  }
  return data_.get();
}

Result<std::string_view> decompress_chunk(ChunkCompression compression, std::string_view data,
                                          uint64_t size, ChunkBuffer& buffer) {
  if (compression == ChunkCompression::kNone) {
    if (data.size() != size)
      return bad_input(fmt::format("it holds {} bytes where it says {}", data.size(), size));
    return data;
  }
  if (size > kMaxChunkBytes || size / kMaxRatio > data.size())
    return bad_input(
        fmt::format("it claims {} bytes uncompressed from {} (a damaged size)", size, data.size()));
  char* out = buffer.room(size);
  if (compression == ChunkCompression::kLz4) return lz4_frame(data, size, out);
  if (compression == ChunkCompression::kBz2) {
    auto length = static_cast<unsigned int>(size);
    const int rc = BZ2_bzBuffToBuffDecompress(out, &length, const_cast<char*>(data.data()),
                                              static_cast<unsigned int>(data.size()), 0, 0);
    if (rc != BZ_OK || length != size)
      return bad_input(fmt::format("a bz2 chunk does not decompress (bzip2 error {})", rc));
    return std::string_view(out, size);
  }
  const size_t n = ZSTD_decompress(out, size, data.data(), data.size());
  if (ZSTD_isError(n) || n != size)
    return bad_input(std::string("a zstd chunk does not decompress: ") +
                     (ZSTD_isError(n) ? ZSTD_getErrorName(n) : "its size is not the one it says"));
  return std::string_view(out, size);
}

}  // namespace gyrocal
