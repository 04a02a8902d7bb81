// A file read where its reader asks, through one buffer, so that a log of gigabytes costs a
// block of memory rather than its size (fresh memory is dear: the kernel zeroes every page of
// it, and a whole file read into it took longer than the decoding). `at` gives the bytes
// [offset, offset + length) as a view valid until its next call; the buffer is refilled from
// there on, a block at a time, so that records read in order cost one system call a block.
// `read` gives the same bytes to another thread, each with its own memory. Or bytes already in
// memory, for the same reader (a parse of a buffer: the fuzzers, the tests).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <string_view>

#include "core/base/result.hpp"

namespace gyrocal {

class FileWindow {
 public:
  // A regular file opened, its size taken once; anything else (a pipe, a terminal) read whole.
  static Result<FileWindow> open(const std::string& path);
  FileWindow() = default;
  FileWindow(std::string bytes, std::string path);
  ~FileWindow();
  FileWindow(FileWindow&& other) noexcept;
  FileWindow& operator=(FileWindow&& other) noexcept;
  FileWindow(const FileWindow&) = delete;
  FileWindow& operator=(const FileWindow&) = delete;

  const std::string& path() const { return path_; }
  uint64_t size() const { return size_; }

  // [offset, offset + length), which must lie within size(): a view valid until the next call.
  // An error where the file no longer holds them (it shrank) or cannot be read.
  Result<std::string_view> at(uint64_t offset, uint64_t length);

  // Room the caller gives for `length` bytes (asked for only when the bytes are not in memory).
  using Room = std::function<char*(size_t length)>;
  // The same bytes for another reader: a view of the memory, or read into `room(length)`.
  // Thread-safe; the window's own buffer is untouched.
  Result<std::string_view> read(uint64_t offset, uint64_t length, const Room& room) const;

 private:
  // At least `length` bytes from `offset` into `into`, as many as `most` where the file has
  // them: how many it read.
  Result<uint64_t> fill(char* into, uint64_t offset, uint64_t length, uint64_t most) const;

  std::string path_;
  std::string memory_;  // the bytes, where the window is over memory
  int fd_ = -1;         // else the file
  uint64_t size_ = 0;
  std::unique_ptr<char[]> buffer_;
  size_t capacity_ = 0;
  uint64_t buffer_at_ = 0;  // the file offset of buffer_[0]
  size_t buffered_ = 0;
};

}  // namespace gyrocal
