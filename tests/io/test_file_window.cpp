// A file read through one buffer (io/files/file_window.hpp): every range asked for, in order or
// not, within a block or across several, is the file's bytes; a range past the end, a file cut
// short after it was opened, and a pipe (read whole) each say what they are.
#include "io/files/file_window.hpp"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <string>
#include <thread>

#include "core/base/random.hpp"
#include "tests/support/test_support.hpp"

namespace gyrocal {
namespace {

// 3 MiB of bytes that differ from one offset to the next.
std::string bytes_of_a_file() {
  std::string out(3 << 20, '\0');
  for (size_t i = 0; i < out.size(); ++i) out[i] = static_cast<char>((i * 2654435761u) >> 13);
  return out;
}

TEST(FileWindow, EveryRangeIsTheFilesBytesFromMemoryAndFromTheFile) {
  testing::TempDir dir;
  const std::string content = bytes_of_a_file();
  testing::write_text(dir / "f.bin", content);
  auto file = FileWindow::open(dir / "f.bin");
  ASSERT_TRUE(file.ok()) << file.error().message;
  FileWindow memory(content, "f.bin");
  ASSERT_EQ(file->size(), content.size());
  Random rng(11);
  for (int i = 0; i < 2000; ++i) {
    // In order most of the time, as a log's records are read; now and then a jump back, and a
    // range longer than a block.
    const auto offset = static_cast<uint64_t>(rng.uniform() * static_cast<double>(content.size()));
    const uint64_t room = content.size() - offset;
    const uint64_t length =
        i % 97 == 0 ? room : static_cast<uint64_t>(rng.uniform() * 300) % (room + 1);
    auto from_file = file->at(offset, length);
    ASSERT_TRUE(from_file.ok()) << from_file.error().message;
    EXPECT_EQ(*from_file, std::string_view(content).substr(offset, length)) << offset;
    EXPECT_EQ(*memory.at(offset, length), *from_file);
    std::string into;
    auto read = file->read(offset, length, [&](size_t n) {
      into.resize(n);
      return into.data();
    });
    ASSERT_TRUE(read.ok());
    EXPECT_EQ(*read, *from_file);
  }
  EXPECT_TRUE(file->at(content.size(), 0).ok());
  auto past = file->at(content.size() - 4, 5);
  ASSERT_FALSE(past.ok());
  EXPECT_NE(past.error().message.find("past the file's"), std::string::npos);
}

TEST(FileWindow, AFileCutShortAfterItWasOpenedSaysWhereItNowEnds) {
  testing::TempDir dir;
  testing::write_text(dir / "f.bin", bytes_of_a_file());
  auto file = FileWindow::open(dir / "f.bin");
  ASSERT_TRUE(file.ok());
  ASSERT_EQ(::truncate((dir / "f.bin").c_str(), 1000), 0);
  EXPECT_TRUE(file->at(10, 20).ok());  // still there
  auto lost = file->at(2000000, 10);
  ASSERT_FALSE(lost.ok());
  EXPECT_NE(lost.error().message.find("f.bin: the file ends at byte 2000000 while it is read"),
            std::string::npos)
      << lost.error().message;
  EXPECT_EQ(lost.error().code, ErrorCode::kBadInput);
}

TEST(FileWindow, APipeIsReadWholeAndAMissingFileNamed) {
  testing::TempDir dir;
  const std::string fifo = dir / "fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  std::thread writer([&] { testing::write_text(fifo, "through a pipe"); });
  auto piped = FileWindow::open(fifo);
  writer.join();
  ASSERT_TRUE(piped.ok()) << piped.error().message;
  EXPECT_EQ(*piped->at(0, piped->size()), "through a pipe");
  auto missing = FileWindow::open(dir / "none.mcap");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("cannot open " + (dir / "none.mcap")), std::string::npos);
}

}  // namespace
}  // namespace gyrocal
