#include "io/logs/chunk_pipeline.hpp"

#include <zlib.h>

#include <algorithm>
#include <system_error>

namespace gyrocal {

namespace {
// Chunks each worker may have decompressed ahead of the reader.
constexpr size_t kAheadPerWorker = 2;
// Below this many bytes of records in all, threads cost more than they save: the reader
// decompresses each chunk itself.
constexpr uint64_t kThreadsFromBytes = uint64_t{4} << 20;
}  // namespace

ChunkPipeline::ChunkPipeline(const FileWindow& file, std::vector<PipelinedChunk> chunks,
                             size_t threads)
    : file_(file), chunks_(std::move(chunks)) {
  const size_t cores = std::clamp<size_t>(std::thread::hardware_concurrency(), 1, 16);
  uint64_t bytes = 0;
  for (const PipelinedChunk& c : chunks_) bytes += c.size;
  const size_t wanted = threads > 0 ? threads : bytes < kThreadsFromBytes ? 0 : cores;
  workers_ = std::min(wanted, chunks_.size());
  slots_ = std::vector<Slot>(std::max<size_t>(workers_ * kAheadPerWorker, 1));
  try {
    for (size_t w = 0; w < workers_; ++w) threads_.emplace_back([this, w] { work(w); });
  } catch (const std::system_error&) {
    // Not every thread to be had (worker w takes chunks w, w + n, ...): none then, and next()
    // decompresses each chunk itself.
    stop();
    std::lock_guard lock(mutex_);
    stopping_ = false;
    workers_ = 0;
  }
}

ChunkPipeline::~ChunkPipeline() {
  stop();
}

void ChunkPipeline::stop() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  changed_.notify_all();
  for (std::thread& t : threads_) t.join();
  threads_.clear();
}

namespace {
Result<DecompressedChunk> decompress(const FileWindow& file, const PipelinedChunk& chunk,
                                     ChunkBuffer& stored, ChunkBuffer& buffer) {
  auto data = file.read(chunk.offset, chunk.stored,
                        [&stored](size_t length) { return stored.room(length); });
  if (!data) return data.error();
  auto records = decompress_chunk(chunk.compression, *data, chunk.size, buffer);
  if (!records) return records.error();
  DecompressedChunk out{*records, 0};
  if (chunk.crc)
    out.crc = static_cast<uint32_t>(
        crc32_z(0, reinterpret_cast<const Bytef*>(records->data()), records->size()));
  return out;
}
}  // namespace

void ChunkPipeline::work(size_t worker) {
  for (size_t i = worker; i < chunks_.size(); i += workers_) {
    Slot* slot;
    {
      std::unique_lock lock(mutex_);
      // Chunk i's slot is free once the reader is done with the chunk slots_.size() before it.
      changed_.wait(lock, [&] { return stopping_ || i < released_ + slots_.size(); });
      if (stopping_) return;
      slot = &slots_[i % slots_.size()];
    }
    Result<DecompressedChunk> result = decompress(file_, chunks_[i], slot->stored, slot->buffer);
    {
      std::lock_guard lock(mutex_);
      slot->done = std::move(result);
    }
    changed_.notify_all();
  }
}

Result<DecompressedChunk> ChunkPipeline::next() {
  std::unique_lock lock(mutex_);
  if (next_ >= chunks_.size()) return bad_input("no chunk left");  // the caller's mistake
  const size_t i = next_;
  released_ = i;  // the chunk given last is read: its slot is free
  changed_.notify_all();
  Slot& slot = slots_[i % slots_.size()];
  if (workers_ == 0) {
    ++next_;
    lock.unlock();
    return decompress(file_, chunks_[i], slot.stored, slot.buffer);
  }
  changed_.wait(lock, [&] { return slot.done.has_value(); });
  Result<DecompressedChunk> out = std::move(*slot.done);
  slot.done.reset();
  ++next_;  // its buffer stays the reader's until the next call releases it
  return out;
}

}  // namespace gyrocal
