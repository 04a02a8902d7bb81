#include "io/files/atomic_file.hpp"

#include <fcntl.h>
#include <linux/fs.h>
#include <sys/ioctl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "io/files/huge_pages.hpp"

namespace gyrocal {

namespace {
std::string os_error(const std::string& what, const std::string& path) {
  return what + " " + path + ": " + std::strerror(errno);
}

Status sync_directory_of(const std::string& path) {
  const std::string dir = std::filesystem::path(path).parent_path().string();
  const std::string name = dir.empty() ? "." : dir;
  const int fd = ::open(name.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return io_error(os_error("cannot open directory", name));
  // EINVAL: a file system that cannot sync a directory (it has nothing to sync).
  const bool synced = ::fsync(fd) == 0 || errno == EINVAL;
  const int sync_errno = errno;
  ::close(fd);
  errno = sync_errno;
  if (!synced) return io_error(os_error("cannot flush directory", name));
  return ok_status();
}

// Closes `fd` after a failure and removes the half-written `part`, keeping the failure's errno
// for the message.
Error abandon_part(int fd, const std::string& part, const std::string& what) {
  const int failure = errno;
  if (fd >= 0) ::close(fd);
  ::unlink(part.c_str());
  errno = failure;
  return io_error(os_error(what, part));
}

// fsync and close; on failure the part file is removed.
Status flush_and_close(int fd, const std::string& part) {
  if (::fsync(fd) != 0) return abandon_part(fd, part, "cannot flush");
  if (::close(fd) != 0) return abandon_part(-1, part, "cannot flush");
  return ok_status();
}
}  // namespace

Status write_all(int fd, const char* data, size_t size, const std::string& path) {
  for (size_t done = 0; done < size;) {
    const ssize_t n = ::write(fd, data + done, size - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      return io_error(os_error("cannot write", path));
    }
    done += static_cast<size_t>(n);
  }
  return ok_status();
}

Status write_file_atomic(const std::string& path, const std::string& content) {
  const std::string part = path + ".part";
  const int fd = ::open(part.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return io_error(os_error("cannot create", part));
  Status written = write_all(fd, content.data(), content.size(), part);
  if (!written) {
    ::close(fd);
    ::unlink(part.c_str());
    return written;
  }
  Status flushed = flush_and_close(fd, part);
  if (!flushed) return flushed;
  return commit_file(part, path);
}

Status commit_file(const std::string& part_path, const std::string& final_path) {
  if (std::rename(part_path.c_str(), final_path.c_str()) != 0) {
    const Error e = io_error(os_error("cannot rename " + part_path + " to", final_path));
    ::unlink(part_path.c_str());
    return e;
  }
  return sync_directory_of(final_path);
}

namespace {
// The rest of `in` appended to `out`: in the kernel when it can (no trip through user space;
// a server-side copy on NFS), else, from wherever the kernel stopped
// (EXDEV, ENOSYS, EINVAL...), through a buffer.
Status copy_rest(int in, int out, const std::string& source, const std::string& part) {
  for (;;) {
    const ssize_t n = ::copy_file_range(in, nullptr, out, nullptr, size_t{1} << 30, 0);
    if (n < 0 && errno == EINTR) continue;
    if (n == 0) return ok_status();
    if (n < 0) break;
  }
  std::string buffer(1 << 20, '\0');
  for (;;) {
    const ssize_t n = ::read(in, buffer.data(), buffer.size());
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return io_error(os_error("cannot read", source));
    if (n == 0) return ok_status();
    Status written = write_all(out, buffer.data(), static_cast<size_t>(n), part);
    if (!written) return written;
  }
}
}  // namespace

const char* to_string(KeptAs kept) {
  switch (kept) {
    case KeptAs::kHardLink:
      return "hard_link";
    case KeptAs::kReflink:
      return "reflink";
    case KeptAs::kCopy:
      return "copy";
  }
  return "copy";
}

Result<KeptAs> keep_file_atomic(const std::string& source, const std::string& dest) {
  const int in = ::open(source.c_str(), O_RDONLY | O_CLOEXEC);
  if (in < 0) return io_error(os_error("cannot open", source));
  // Whatever holds the source's data now, on disk before the session names it.
  if (::fsync(in) != 0 && errno != EINVAL && errno != EROFS) {
    const Error e = io_error(os_error("cannot flush", source));
    ::close(in);
    return e;
  }
  struct stat from {};
  struct stat to {};
  if (::fstat(in, &from) == 0 && ::stat(dest.c_str(), &to) == 0 && from.st_dev == to.st_dev &&
      from.st_ino == to.st_ino) {
    ::close(in);  // already the same file (a session replayed into itself)
    return KeptAs::kHardLink;
  }
  const std::string part = dest + ".part";
  ::unlink(part.c_str());  // a leftover of an interrupted keep
  if (::link(source.c_str(), part.c_str()) == 0) {
    ::close(in);
    GYROCAL_TRY(commit_file(part, dest));
    return KeptAs::kHardLink;
  }
  // EXDEV (another file system), EPERM (one that refuses links), EMLINK...: write a file.
  const int out = ::open(part.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (out < 0) {
    const Error e = io_error(os_error("cannot create", part));
    ::close(in);
    return e;
  }
  KeptAs kept = KeptAs::kReflink;
  Status copied = ok_status();
  if (::ioctl(out, FICLONE, in) != 0) {
    kept = KeptAs::kCopy;
    copied = copy_rest(in, out, source, part);
  }
  ::close(in);
  if (!copied) {
    ::close(out);
    ::unlink(part.c_str());
    return copied.error();
  }
  GYROCAL_TRY(flush_and_close(out, part));
  GYROCAL_TRY(commit_file(part, dest));
  return kept;
}

Status make_directories(const std::string& path) {
  std::error_code ec;
  std::filesystem::create_directories(path, ec);
  if (ec) return io_error("cannot create directory " + path + ": " + ec.message());
  return ok_status();
}

Error file_error(const std::string& what, int error_number) {
  const std::string message = what + ": " + std::strerror(error_number);
  switch (error_number) {
    case ENOENT:
    case ENOTDIR:
    case EISDIR:
    case ENAMETOOLONG:
    case ELOOP:
      return bad_input(message);
    default:
      return io_error(message + " (a system failure, not the file's content)");
  }
}

Result<std::string> read_open_file(int fd, const std::string& path) {
  std::string content;
  struct stat st {};
  if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode)) {
    content.reserve(static_cast<size_t>(st.st_size));
    if (content.capacity() >= kHugePagesFrom)
      ask_for_huge_pages(content.data(), content.capacity());
  }
  char buffer[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return file_error("cannot read " + path, errno);
    if (n == 0) break;
    content.append(buffer, static_cast<size_t>(n));
  }
  return content;
}

Result<std::string> read_file(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return file_error("cannot open " + path, errno);
  auto content = read_open_file(fd, path);
  ::close(fd);
  return content;
}

}  // namespace gyrocal
