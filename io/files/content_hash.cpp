#include "io/files/content_hash.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>
#include <xxhash.h>

#include <cerrno>
#include <cstring>
#include <new>
#include <vector>

namespace gyrocal {

struct ContentHash::State {
  XXH3_state_t* xxh = nullptr;
};

ContentHash::ContentHash() : state_(std::make_unique<State>()) {
  state_->xxh = XXH3_createState();
  if (!state_->xxh) throw std::bad_alloc();
  XXH3_64bits_reset(state_->xxh);
}

ContentHash::ContentHash(ContentHash&&) noexcept = default;
ContentHash& ContentHash::operator=(ContentHash&& other) noexcept {
  if (this != &other) {
    if (state_) XXH3_freeState(state_->xxh);
    state_ = std::move(other.state_);
  }
  return *this;
}

ContentHash::~ContentHash() {
  if (state_) XXH3_freeState(state_->xxh);
}

void ContentHash::update(const char* data, size_t size) {
  XXH3_64bits_update(state_->xxh, data, size);
}

uint64_t ContentHash::digest() const {
  return XXH3_64bits_digest(state_->xxh);
}

std::string hash_hex(uint64_t hash) {
  return fmt::format("{:016x}", hash);
}

Result<uint64_t> hash_file(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return io_error("cannot open " + path + ": " + std::strerror(errno));
  auto digest = hash_file(fd, path);
  ::close(fd);
  return digest;
}

Result<uint64_t> hash_file(int fd, const std::string& path) {
  ContentHash hash;
  std::vector<char> buffer(1 << 20);
  for (off_t offset = 0;;) {
    const ssize_t n = ::pread(fd, buffer.data(), buffer.size(), offset);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return io_error("cannot read " + path + ": " + std::strerror(errno));
    if (n == 0) break;
    hash.update(buffer.data(), static_cast<size_t>(n));
    offset += n;
  }
  return hash.digest();
}

}  // namespace gyrocal
