// Writes a capture's raw samples as CSV (the format csv_reader reads) to NAME.part, and
// commits it durably to NAME when the capture is complete. Values are written with fixed
// precision (1e-6 of their unit), formatted by hand: the writer must keep up with millions of
// samples per second.
#pragma once

#include <string>

#include "core/base/result.hpp"
#include "core/base/sample.hpp"
#include "io/files/content_hash.hpp"

namespace gyrocal {

// The header line (with its end) for these channels: t,gx,gy,gz[,ax,ay,az][,mx,my,mz][,temp].
std::string sample_csv_header(const Channels& channels);
// Room a row may take: eleven values of at most 31 characters and their separators.
inline constexpr size_t kMaxSampleRowBytes = 11 * 32;
// Writes one row (with its end) at `out`, which must have kMaxSampleRowBytes of room; returns
// the end of what it wrote.
char* write_sample_row(char* out, const Sample& s, const Channels& channels);

class SampleCsvWriter {
 public:
  SampleCsvWriter() = default;
  SampleCsvWriter(const SampleCsvWriter&) = delete;
  SampleCsvWriter& operator=(const SampleCsvWriter&) = delete;
  ~SampleCsvWriter();

  Status open(const std::string& final_path, const Channels& channels);
  Status write(const Sample& s) {
    if (buffer_.size() - used_ < kMaxSampleRowBytes) {
      Status flushed = flush();
      if (!flushed) return flushed;
    }
    append_row(s);
    return ok_status();
  }
  Status commit();  // flush, fsync, rename into place; on failure the .part file is removed
  void abandon();   // close and remove the .part file
  // A capture that failed part way (a device unplugged): what was written so far, renamed to
  // NAME.failed for diagnosis, outside what the session reads; its path.
  Result<std::string> keep_as_failed();
  // The hash of the file's bytes (content_hash.hpp), complete once committed.
  uint64_t content_hash() const { return hash_.digest(); }

 private:
  void append_row(const Sample& s);
  Status flush();

  int fd_ = -1;
  std::string final_path_, part_path_;
  Channels channels_;
  std::string buffer_;
  size_t used_ = 0;
  ContentHash hash_;
};

}  // namespace gyrocal
