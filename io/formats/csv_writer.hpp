// Writes a capture's raw samples as CSV (the format csv_reader reads) to NAME.part, and
// commits it durably to NAME when the capture is complete. Values are written with fixed
// precision (1e-6 of their unit), formatted by hand: the writer must keep up with millions of
// samples per second.
#pragma once

#include <string>

#include "core/result.hpp"
#include "core/sample.hpp"

namespace gyrocal {

class SampleCsvWriter {
 public:
  SampleCsvWriter() = default;
  SampleCsvWriter(const SampleCsvWriter&) = delete;
  SampleCsvWriter& operator=(const SampleCsvWriter&) = delete;
  ~SampleCsvWriter();

  Status open(const std::string& final_path, const Channels& channels);
  Status write(const Sample& s) {
    if (buffer_.size() - used_ < kMaxRowBytes) {
      Status flushed = flush();
      if (!flushed) return flushed;
    }
    append_row(s);
    return ok_status();
  }
  Status commit();  // flush, fsync, rename into place
  void abandon();   // close and remove the .part file

 private:
  static constexpr size_t kMaxRowBytes = 11 * 32;
  void append_row(const Sample& s);
  void append_number(double x);
  Status flush();

  int fd_ = -1;
  std::string final_path_, part_path_;
  Channels channels_;
  std::string buffer_;
  size_t used_ = 0;
};

}  // namespace gyrocal
