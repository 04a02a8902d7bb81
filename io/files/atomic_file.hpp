// Durable writes. A file is written beside its destination as NAME.part, flushed to disk and
// renamed over it, and the directory is synced: a crash or kill -9 at any moment leaves the old
// file or the new one, never a torn one.
#pragma once

#include <string>

#include "core/base/result.hpp"

namespace gyrocal {

Status write_file_atomic(const std::string& path, const std::string& content);
// Renames a finished .part file into place durably (fsync of file and directory).
Status commit_file(const std::string& part_path, const std::string& final_path);
// How keep_file_atomic brought a file in.
enum class KeptAs { kHardLink, kReflink, kCopy };
const char* to_string(KeptAs kept);  // "hard_link", "reflink", "copy"
// Makes `dest` durably hold what `source` holds, writing as little as the file system lets:
// a hard link (no data written) where both are on one file system, else a reflink (shared
// blocks: btrfs, XFS), else a copy in the kernel (copy_file_range), each made as DEST.part and
// renamed into place. The source is fsynced first, so `dest` never names data a crash could
// still take. A hard link shares the file with the outside: the caller keeps its hash.
Result<KeptAs> keep_file_atomic(const std::string& source, const std::string& dest);
// Writes all `size` bytes to an open descriptor, retrying interrupted writes; `path` names it
// in the error.
Status write_all(int fd, const char* data, size_t size, const std::string& path);
Status make_directories(const std::string& path);
// The error of a failed open or read: `what` ("cannot open FILE") and the errno's text. A name
// that leads nowhere (ENOENT, ENOTDIR, EISDIR, ...) is bad input (exit 2), for the user to
// correct; a file that is there but cannot be read (EACCES, EIO, ...) is a system failure
// (exit 1), and the message says so.
Error file_error(const std::string& what, int error_number);
Result<std::string> read_file(const std::string& path);
// The rest of an open file's bytes (a pipe's, which come once), `path` named in the error; the
// descriptor stays the caller's.
Result<std::string> read_open_file(int fd, const std::string& path);

}  // namespace gyrocal
