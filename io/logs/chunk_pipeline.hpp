// A log's chunks read and decompressed ahead of their reading, on threads of their own: the
// reader decodes one chunk's records while the next ones are read from the file, decompress
// and have their CRCs computed, so that a long MCAP or bag is read at the speed of its
// decompression spread over the cores, not of decompression and decoding one after the other,
// and in the memory of a few chunks, not of the file.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <optional>
#include <string_view>
#include <thread>
#include <vector>

#include "core/base/result.hpp"
#include "io/files/file_window.hpp"
#include "io/logs/chunk_compression.hpp"

namespace gyrocal {

struct PipelinedChunk {
  ChunkCompression compression = ChunkCompression::kNone;
  uint64_t offset = 0, stored = 0;  // where its records are in the file, as stored
  uint64_t size = 0;                // their size, uncompressed
  bool crc = false;                 // whether to compute the CRC-32 of its records
};

struct DecompressedChunk {
  std::string_view records;  // valid until the next call to next()
  uint32_t crc = 0;          // of the records, where asked for
};

class ChunkPipeline {
 public:
  // The chunks of `file`, which must outlive the pipeline. `threads` 0: one per core, none (the
  // reader decompresses each chunk) for a few megabytes.
  ChunkPipeline(const FileWindow& file, std::vector<PipelinedChunk> chunks, size_t threads = 0);
  ~ChunkPipeline();
  ChunkPipeline(const ChunkPipeline&) = delete;
  ChunkPipeline& operator=(const ChunkPipeline&) = delete;

  // The chunks in their order, one a call: its records, or the error of its reading or its
  // decompression.
  Result<DecompressedChunk> next();

 private:
  struct Slot {
    ChunkBuffer stored;                             // the chunk as read from a file
    ChunkBuffer buffer;                             // its records, decompressed
    std::optional<Result<DecompressedChunk>> done;  // set by a worker, taken by next()
  };
  void work(size_t worker);
  void stop();

  const FileWindow& file_;
  std::vector<PipelinedChunk> chunks_;
  std::vector<Slot> slots_;  // chunk i goes into slot i % slots_.size()
  size_t workers_ = 0;
  size_t next_ = 0;      // the chunk next() gives next
  size_t released_ = 0;  // the chunks before it the reader is done with
  std::mutex mutex_;
  std::condition_variable changed_;
  bool stopping_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace gyrocal
