// A long CSV file read in parts at once, one per core: the fast path that loads a whole record
// (io/formats/rate_log.hpp). The rows after the header are cut at line starts into parts, each
// read with pread(2) in large blocks — not mapped: a file truncated meanwhile ends a read, never
// the process — and handed out a run of whole lines at a time. Only the plain-row parser
// (plain_row.hpp) reads them; anything it declines is for CsvSampleReader, which decides and
// words every case, to read the file again.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

namespace gyrocal {

struct CsvPart {
  uint64_t begin = 0, end = 0;  // bytes [begin, end) of the file; begin is a line's start
};

class CsvPartReader {
 public:
  CsvPartReader(int fd, CsvPart part);

  // The next run of whole lines of the part, [begin, end): it ends just after a '\n', or at the
  // part's end, and kRowPadding readable bytes follow it. False at the part's end or when a
  // read fails (failed()).
  bool next_lines(const char*& begin, const char*& end);
  bool failed() const { return failed_; }

 private:
  int fd_;
  CsvPart part_;
  uint64_t next_ = 0;  // the file offset of buffer_[filled_]
  std::vector<char> buffer_;
  size_t filled_ = 0, handed_ = 0;  // bytes read into buffer_, and handed out
  bool failed_ = false;
};

// [begin, end) cut into parts in the proportions `shares` (at most as many parts), each
// starting at a line start; nullopt when a read fails.
std::optional<std::vector<CsvPart>> cut_into_parts(int fd, uint64_t begin, uint64_t end,
                                                   const std::vector<double>& shares);
// The '\n's in a part; nullopt when a read fails.
std::optional<int64_t> count_newlines(int fd, CsvPart part);
// The '\n's in [begin, end).
int64_t newlines_in(const char* begin, const char* end);

}  // namespace gyrocal
