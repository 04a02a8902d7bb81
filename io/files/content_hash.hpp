// The content hash of a file's bytes: XXH3, 64 bits (Debian's libxxhash), streamed as the
// bytes pass through a reader or writer, at memory speed. The session keeps each step's raw
// file with its hash, so that a file shared with the outside (a hard link to a replayed log)
// is known to still hold the samples the step was measured from.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "core/base/result.hpp"

namespace gyrocal {

class ContentHash {
 public:
  ContentHash();
  ContentHash(ContentHash&&) noexcept;
  ContentHash& operator=(ContentHash&&) noexcept;
  ~ContentHash();

  void update(const char* data, size_t size);
  // The hash of every byte given so far (more may follow).
  uint64_t digest() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

// As session.json writes it: sixteen lower-case hex digits.
std::string hash_hex(uint64_t hash);
// The hash of a whole file; the error names it.
Result<uint64_t> hash_file(const std::string& path);
// The same of a file already open (read from its start, whatever its offset), named `path`.
Result<uint64_t> hash_file(int fd, const std::string& path);

}  // namespace gyrocal
