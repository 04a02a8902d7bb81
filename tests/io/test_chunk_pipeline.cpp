// The chunk pipeline: chunks read and decompressed ahead on other threads come out in their
// order, each its own records with their CRC, whatever the threads, from memory or from a file;
// a chunk that does not decompress, or that a file cut short no longer holds, is an error at its
// turn; a reader that stops early leaves no thread behind.
#include <gtest/gtest.h>
#include <zlib.h>
#include <zstd.h>

#include <unistd.h>

#include <string>
#include <vector>

#include "io/logs/chunk_pipeline.hpp"
#include "tests/support/test_support.hpp"

namespace gyrocal {
namespace {

// Chunk i's records: distinct in content and in length.
std::string records_of(size_t i) {
  std::string out;
  for (size_t k = 0; k < 200 + 37 * (i % 11); ++k) out += "chunk " + std::to_string(i) + " ";
  return out;
}

std::string zstd(const std::string& in) {
  std::string out(ZSTD_compressBound(in.size()), '\0');
  out.resize(ZSTD_compress(out.data(), out.size(), in.data(), in.size(), 1));
  return out;
}

uint32_t crc_of(const std::string& s) {
  return static_cast<uint32_t>(crc32_z(0, reinterpret_cast<const Bytef*>(s.data()), s.size()));
}

struct Chunks {
  std::vector<std::string> records, stored;
  std::string file;  // the stored chunks one after the other
  std::vector<PipelinedChunk> pipelined;
  FileWindow window() const { return FileWindow(file, "chunks.bin"); }
};

// `n` chunks, every third stored uncompressed; `damaged` (if < n) not a zstd frame.
Chunks chunks(size_t n, size_t damaged = SIZE_MAX) {
  Chunks c;
  for (size_t i = 0; i < n; ++i) {
    c.records.push_back(records_of(i));
    c.stored.push_back(i % 3 == 2 ? c.records.back() : zstd(c.records.back()));
    if (i == damaged) c.stored.back()[0] ^= 0x55;
  }
  for (size_t i = 0; i < n; ++i) {
    c.pipelined.push_back({i % 3 == 2 ? ChunkCompression::kNone : ChunkCompression::kZstd,
                           c.file.size(), c.stored[i].size(), c.records[i].size(), true});
    c.file += c.stored[i];
  }
  return c;
}

TEST(ChunkPipeline, GivesEveryChunkInOrderWhateverTheThreads) {
  for (size_t threads : {1, 2, 3, 8}) {
    const Chunks c = chunks(100);
    const FileWindow memory = c.window();
    ChunkPipeline pipeline(memory, c.pipelined, threads);
    for (size_t i = 0; i < c.records.size(); ++i) {
      auto chunk = pipeline.next();
      ASSERT_TRUE(chunk.ok()) << chunk.error().message;
      ASSERT_EQ(chunk->records, c.records[i]) << threads << " threads, chunk " << i;
      EXPECT_EQ(chunk->crc, crc_of(c.records[i]));
      if (i % 3 == 2) {  // not copied
        EXPECT_EQ(chunk->records.data(), memory.read(c.pipelined[i].offset, 1, {})->data());
      }
    }
    EXPECT_FALSE(pipeline.next().ok());  // past the last
  }
}

TEST(ChunkPipeline, ReadsTheChunksFromAFileAsFromMemory) {
  testing::TempDir dir;
  const Chunks c = chunks(60);
  testing::write_text(dir / "chunks.bin", c.file);
  for (size_t threads : {1, 3}) {
    auto file = FileWindow::open(dir / "chunks.bin");
    ASSERT_TRUE(file.ok()) << file.error().message;
    ChunkPipeline pipeline(*file, c.pipelined, threads);
    for (size_t i = 0; i < c.records.size(); ++i) {
      auto chunk = pipeline.next();
      ASSERT_TRUE(chunk.ok()) << chunk.error().message;
      ASSERT_EQ(chunk->records, c.records[i]) << threads << " threads, chunk " << i;
      EXPECT_EQ(chunk->crc, crc_of(c.records[i]));
    }
  }
}

// Another program cuts the file short after it was opened: the chunks it still holds come out,
// the first it does not is an error that names the file and where it now ends.
TEST(ChunkPipeline, AFileCutShortWhileReadIsAnErrorAtTheChunkItLost) {
  testing::TempDir dir;
  const Chunks c = chunks(30);
  testing::write_text(dir / "chunks.bin", c.file);
  auto file = FileWindow::open(dir / "chunks.bin");
  ASSERT_TRUE(file.ok()) << file.error().message;
  const uint64_t cut = c.pipelined[20].offset + 3;
  ASSERT_EQ(::truncate((dir / "chunks.bin").c_str(), static_cast<off_t>(cut)), 0);
  ChunkPipeline pipeline(*file, c.pipelined, 1);
  for (size_t i = 0; i < 20; ++i) ASSERT_EQ(pipeline.next()->records, c.records[i]);
  auto lost = pipeline.next();
  ASSERT_FALSE(lost.ok());
  EXPECT_NE(lost.error().message.find("chunks.bin: the file ends at byte " + std::to_string(cut) +
                                      " while it is read"),
            std::string::npos)
      << lost.error().message;
}

TEST(ChunkPipeline, ADamagedChunkIsAnErrorAtItsTurn) {
  const Chunks c = chunks(40, 16);  // a zstd chunk
  const FileWindow memory = c.window();
  ChunkPipeline pipeline(memory, c.pipelined, 2);
  for (size_t i = 0; i < 16; ++i) ASSERT_EQ(pipeline.next()->records, c.records[i]);
  auto damaged = pipeline.next();
  ASSERT_FALSE(damaged.ok());
  EXPECT_NE(damaged.error().message.find("a zstd chunk does not decompress"), std::string::npos)
      << damaged.error().message;
  EXPECT_EQ(pipeline.next()->records, c.records[17]);  // the ones after it still there
}

// The reader stops after a few chunks (an error of its own): the pipeline's end stops its
// threads, which wait for free slots, without the chunks left.
TEST(ChunkPipeline, AReaderThatStopsEarlyLeavesNoThreadBehind) {
  const Chunks c = chunks(500);
  const FileWindow memory = c.window();
  for (int run = 0; run < 20; ++run) {
    ChunkPipeline pipeline(memory, c.pipelined, 3);
    ASSERT_EQ(pipeline.next()->records, c.records[0]);
  }
  ChunkPipeline none(memory, {}, 2);
  EXPECT_FALSE(none.next().ok());
}

}  // namespace
}  // namespace gyrocal
