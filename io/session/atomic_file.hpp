// Durable writes. A file is written beside its destination as NAME.part, flushed to disk and
// renamed over it, and the directory is synced: a crash or kill -9 at any moment leaves the old
// file or the new one, never a torn one.
#pragma once

#include <string>

#include "core/result.hpp"

namespace gyrocal {

Status write_file_atomic(const std::string& path, const std::string& content);
// Renames a finished .part file into place durably (fsync of file and directory).
Status commit_file(const std::string& part_path, const std::string& final_path);
// Copies a file durably: to DEST.part, fsync, rename.
Status copy_file_atomic(const std::string& source, const std::string& dest);
// Writes all `size` bytes to an open descriptor, retrying interrupted writes; `path` names it
// in the error.
Status write_all(int fd, const char* data, size_t size, const std::string& path);
Status make_directories(const std::string& path);
Result<std::string> read_file(const std::string& path);

}  // namespace gyrocal
