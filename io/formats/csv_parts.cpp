#include "io/formats/csv_parts.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

#include "io/formats/plain_row.hpp"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace gyrocal {

namespace {
constexpr size_t kBlock = size_t{1} << 18;  // in L2 while it is parsed; few page faults to set up

// Reads [offset, offset + size) whole; false on an error or when the file ends first (it
// shrank since its size was taken).
bool read_exactly(int fd, char* to, size_t size, uint64_t offset) {
  while (size > 0) {
    const ssize_t got = ::pread(fd, to, size, static_cast<off_t>(offset));
    if (got < 0 && errno == EINTR) continue;
    if (got <= 0) return false;
    to += got;
    size -= static_cast<size_t>(got);
    offset += static_cast<uint64_t>(got);
  }
  return true;
}
}  // namespace

// Sixteen bytes a step where the CPU has SSE2 (every x86-64 has): each byte lane counts its
// matches, summed before it can overflow.
int64_t newlines_in(const char* b, const char* e) {
  int64_t n = 0;
#if defined(__SSE2__)
  const __m128i newline = _mm_set1_epi8('\n');
  while (e - b >= 16) {
    __m128i lanes = _mm_setzero_si128();
    for (int i = 0; i < 255 && e - b >= 16; ++i, b += 16) {
      const __m128i bytes = _mm_loadu_si128(reinterpret_cast<const __m128i*>(b));
      lanes = _mm_sub_epi8(lanes, _mm_cmpeq_epi8(bytes, newline));  // a match is −1
    }
    const __m128i sums = _mm_sad_epu8(lanes, _mm_setzero_si128());
    n += _mm_cvtsi128_si64(sums) + _mm_cvtsi128_si64(_mm_unpackhi_epi64(sums, sums));
  }
#endif
  return n + std::count(b, e, '\n');
}

CsvPartReader::CsvPartReader(int fd, CsvPart part)
    : fd_(fd), part_(part), next_(part.begin), buffer_(kBlock + kRowPadding) {}

bool CsvPartReader::next_lines(const char*& begin, const char*& end) {
  // The line cut by the last block's end goes to the front; the block is filled behind it.
  std::memmove(buffer_.data(), buffer_.data() + handed_, filled_ - handed_);
  filled_ -= handed_;
  handed_ = 0;
  for (;;) {
    if (filled_ + kRowPadding == buffer_.size()) buffer_.resize(2 * filled_ + kRowPadding);
    const size_t room = buffer_.size() - kRowPadding - filled_;
    const auto size = static_cast<size_t>(std::min<uint64_t>(room, part_.end - next_));
    if (size > 0 && !read_exactly(fd_, buffer_.data() + filled_, size, next_)) {
      failed_ = true;
      return false;
    }
    next_ += size;
    filled_ += size;
    if (next_ == part_.end) {
      handed_ = filled_;  // the part's last lines, the very last perhaps without a '\n'
    } else {
      const void* last = ::memrchr(buffer_.data(), '\n', filled_);
      if (!last) continue;  // a line longer than the buffer: it grows
      handed_ = static_cast<size_t>(static_cast<const char*>(last) - buffer_.data()) + 1;
    }
    if (handed_ == 0) return false;
    begin = buffer_.data();
    end = begin + handed_;
    return true;
  }
}

std::optional<std::vector<CsvPart>> cut_into_parts(int fd, uint64_t begin, uint64_t end,
                                                   const std::vector<double>& shares) {
  std::vector<CsvPart> parts;
  double total = 0;
  for (double share : shares) total += std::max(share, 0.0);
  if (!(total > 0)) return std::vector<CsvPart>{{begin, end}};
  const auto size = static_cast<double>(end - begin);
  uint64_t start = begin;
  double before = 0;
  std::vector<char> probe(4096);
  for (size_t k = 0; k + 1 < shares.size() && start < end; ++k) {
    before += std::max(shares[k], 0.0);
    // The first line start at or after the cut: just past the next '\n' from one byte before
    // it (the cut itself may be a line start).
    uint64_t at = begin + static_cast<uint64_t>(size * before / total);
    if (at <= start) continue;
    --at;
    uint64_t cut = end;
    while (at < end) {
      const auto n = static_cast<size_t>(std::min<uint64_t>(probe.size(), end - at));
      if (!read_exactly(fd, probe.data(), n, at)) return std::nullopt;
      if (const void* nl = std::memchr(probe.data(), '\n', n)) {
        cut = at + static_cast<uint64_t>(static_cast<const char*>(nl) - probe.data()) + 1;
        break;
      }
      at += n;
    }
    if (cut >= end) break;
    parts.push_back({start, cut});
    start = cut;
  }
  parts.push_back({start, end});
  return parts;
}

std::optional<int64_t> count_newlines(int fd, CsvPart part) {
  CsvPartReader reader(fd, part);
  const char *b, *e;
  int64_t lines = 0;
  while (reader.next_lines(b, e)) lines += newlines_in(b, e);
  if (reader.failed()) return std::nullopt;
  return lines;
}

}  // namespace gyrocal
