#include "io/files/file_window.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <utility>

#include "io/files/atomic_file.hpp"

namespace gyrocal {

namespace {
// What one refill reads at least: the records of a log that follow one another come with it.
constexpr uint64_t kBlock = uint64_t{1} << 20;

Status within(const std::string& path, uint64_t size, uint64_t offset, uint64_t length) {
  if (offset <= size && length <= size - offset) return ok_status();
  return bad_input(fmt::format("{}: bytes {}–{} asked for, past the file's {}", path, offset,
                               offset + length, size));
}
}  // namespace

Result<FileWindow> FileWindow::open(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return file_error("cannot open " + path, errno);
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    // A pipe's bytes come once: read from this opening, not another.
    auto bytes = read_open_file(fd, path);
    ::close(fd);
    if (!bytes) return bytes.error();
    return FileWindow(std::move(*bytes), path);
  }
  FileWindow window;
  window.path_ = path;
  window.fd_ = fd;
  window.size_ = static_cast<uint64_t>(st.st_size);
  return window;
}

FileWindow::FileWindow(std::string bytes, std::string path)
    : path_(std::move(path)), memory_(std::move(bytes)), size_(memory_.size()) {}

FileWindow::~FileWindow() {
  if (fd_ >= 0) ::close(fd_);
}

FileWindow::FileWindow(FileWindow&& other) noexcept {
  *this = std::move(other);
}

FileWindow& FileWindow::operator=(FileWindow&& other) noexcept {
  if (this == &other) return *this;
  if (fd_ >= 0) ::close(fd_);
  path_ = std::move(other.path_);
  memory_ = std::move(other.memory_);
  fd_ = std::exchange(other.fd_, -1);
  size_ = std::exchange(other.size_, 0);
  buffer_ = std::move(other.buffer_);
  capacity_ = std::exchange(other.capacity_, 0);
  buffer_at_ = std::exchange(other.buffer_at_, 0);
  buffered_ = std::exchange(other.buffered_, 0);
  return *this;
}

Result<uint64_t> FileWindow::fill(char* into, uint64_t offset, uint64_t length,
                                  uint64_t most) const {
  uint64_t done = 0;
  while (done < most) {
    const ssize_t n = ::pread(fd_, into + done, most - done, static_cast<off_t>(offset + done));
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return file_error("cannot read " + path_, errno);
    if (n == 0) break;
    done += static_cast<uint64_t>(n);
  }
  if (done < length)
    return bad_input(fmt::format(
        "{}: the file ends at byte {} while it is read, {} bytes before the {} it had when "
        "opened (another program cut it short)",
        path_, offset + done, size_ - offset - done, size_));
  return done;
}

Result<std::string_view> FileWindow::at(uint64_t offset, uint64_t length) {
  GYROCAL_TRY(within(path_, size_, offset, length));
  if (fd_ < 0) return std::string_view(memory_).substr(offset, length);
  if (offset < buffer_at_ || offset + length > buffer_at_ + buffered_) {
    const uint64_t want = std::max(length, std::min(kBlock, size_ - offset));
    if (want > capacity_) {
      buffer_ = std::make_unique_for_overwrite<char[]>(want);
      capacity_ = want;
    }
    buffered_ = 0;  // a failed refill leaves nothing buffered
    // The block as far as the file still goes: what was asked for must be there.
    auto got = fill(buffer_.get(), offset, length, want);
    if (!got) return got.error();
    buffer_at_ = offset;
    buffered_ = *got;
  }
  return std::string_view(buffer_.get() + (offset - buffer_at_), length);
}

Result<std::string_view> FileWindow::read(uint64_t offset, uint64_t length,
                                          const Room& room) const {
  GYROCAL_TRY(within(path_, size_, offset, length));
  if (fd_ < 0) return std::string_view(memory_).substr(offset, length);
  char* into = room(length);
  auto got = fill(into, offset, length, length);
  if (!got) return got.error();
  return std::string_view(into, length);
}

}  // namespace gyrocal
