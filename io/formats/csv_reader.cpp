#include "io/formats/csv_reader.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>

#include "io/files/atomic_file.hpp"
#include "io/formats/number_parse.hpp"
#include "io/formats/plain_row.hpp"

namespace gyrocal {

namespace {
constexpr const auto& kColumnNames = kCsvColumnNames;
constexpr size_t kBufferSize = 1 << 18;

std::string trim(std::string s) {
  const auto first = s.find_first_not_of(" \t\"");
  const auto last = s.find_last_not_of(" \t\"\r");
  return first == std::string::npos ? "" : s.substr(first, last - first + 1);
}

// Column names match whatever their case: "GX" and "Temp" are gx and temp.
bool same_name(const std::string& a, const char* b) {
  size_t i = 0;
  for (; i < a.size() && b[i]; ++i)
    if (std::tolower(static_cast<unsigned char>(a[i])) != b[i]) return false;
  return i == a.size() && !b[i];
}
}  // namespace

CsvSampleReader::File::~File() {
  if (fd >= 0) ::close(fd);
}

Result<CsvSampleReader> CsvSampleReader::open(const std::string& path,
                                              const CsvReadOptions& options) {
  CsvSampleReader r;
  r.path_ = path;
  r.options_ = options;
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return file_error("cannot open " + path, errno);
  r.file_ = File(fd);
  struct stat st {};
  if (::fstat(fd, &st) == 0)
    r.modified_ns_ = static_cast<int64_t>(st.st_mtim.tv_sec) * 1'000'000'000 + st.st_mtim.tv_nsec;
  // A small file needs no more than itself (the buffer grows for a longer line).
  const size_t wanted = st.st_size > 0 ? static_cast<size_t>(st.st_size) + 1 : kBufferSize;
  r.buffer_.resize(std::clamp<size_t>(wanted, 4096, kBufferSize) + kRowPadding);
  GYROCAL_TRY(r.parse_header());
  return r;
}

CsvSampleReader::Layout CsvSampleReader::layout() const {
  Layout layout;
  layout.fd = file_.fd;
  layout.data_begin = bytes_consumed();
  layout.format = {field_count_, field_column_.data()};
  layout.scale = scale_;
  layout.scaled = scaled_;
  layout.has_t = has_t_;
  layout.separator = options_.columns.separator;
  return layout;
}

Error CsvSampleReader::at_line(const std::string& message) const {
  return bad_input(path_ + ":" + std::to_string(line_) + ": " + message);
}

// The next line without its terminator; false at the end of the file.
bool CsvSampleReader::next_line(const char*& begin, const char*& end) {
  for (;;) {
    const char* data = buffer_.data();
    const void* nl = std::memchr(data + begin_, '\n', end_ - begin_);
    if (nl || (eof_ && begin_ < end_)) {
      begin = data + begin_;
      end = nl ? static_cast<const char*>(nl) : data + end_;
      line_unterminated_ = !nl;
      begin_ = static_cast<size_t>(end - data) + (nl ? 1 : 0);
      if (end > begin && end[-1] == '\r') --end;
      ++line_;
      // Another separator: read as commas, and a decimal comma as a point.
      if (const char sep = options_.columns.separator; sep != ',') {
        char* p = buffer_.data() + (begin - data);
        for (char* q = p; q != p + (end - begin); ++q) *q = *q == ',' ? '.' : *q == sep ? ',' : *q;
      }
      return true;
    }
    if (eof_) return false;
    // Move the partial line to the front and fill the rest; grow for lines longer than the buffer.
    std::memmove(buffer_.data(), data + begin_, end_ - begin_);
    end_ -= begin_;
    begin_ = 0;
    // The last kRowPadding bytes stay readable past the data, for the parsers' wide loads.
    const size_t capacity = buffer_.size() - kRowPadding;
    if (end_ == capacity) buffer_.resize(2 * capacity + kRowPadding);
    ssize_t read = -1;
    do {
      read = ::read(file_.fd, buffer_.data() + end_, buffer_.size() - kRowPadding - end_);
    } while (read < 0 && errno == EINTR);
    if (read < 0) read_errno_ = errno;
    const size_t got = read > 0 ? static_cast<size_t>(read) : 0;
    hash_.update(buffer_.data() + end_, got);
    end_ += got;
    bytes_read_ += got;
    if (got == 0) eof_ = true;
  }
}

Status CsvSampleReader::parse_header() {
  const char *b, *e;
  do {
    if (!next_line(b, e)) {
      if (read_errno_) return file_error(path_ + ": read error", read_errno_);
      return bad_input(path_ +
                       ": empty: expected a header row naming the columns, e.g. t,gx,gy,gz");
    }
  } while (b == e || *b == '#');
  std::string line(b, e);
  // A byte-order mark, as spreadsheet programs write it, is not part of the first name.
  if (line.starts_with("\xEF\xBB\xBF")) line.erase(0, 3);
  if (line.find(',') == std::string::npos && options_.columns.separator == ',') {
    for (const auto& [separator, name] :
         {std::pair{';', "semicolon"}, std::pair{'\t', "tab"}, std::pair{'|', "pipe"}})
      if (line.find(separator) != std::string::npos)
        return at_line(std::string("the columns are separated by a ") + name +
                       ", not a comma: give separator=" + name +
                       " (replay:DIR,separator=..., or --separator for noise; a decimal comma is "
                       "then read as a point; docs/csv.md)");
  }
  size_t start = 0;
  for (;;) {
    const size_t comma = line.find(',', start);
    header_.push_back(trim(line.substr(start, comma - start)));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  field_count_ = header_.size();
  field_column_.assign(field_count_, -1);
  plain_row_ = plain_parser().row;
  bool present[kColumnCount] = {};
  std::string names;
  for (const auto& h : header_) names += (names.empty() ? "" : ",") + h;
  const ColumnMap& map = options_.columns;
  scale_.fill(1);
  for (int c = 0; c < kColumnCount; ++c) {
    const auto& mapped = map.columns[static_cast<size_t>(c)];
    if (!mapped) continue;
    const auto it = std::find(header_.begin(), header_.end(), mapped->name);
    if (it == header_.end())
      return at_line("the column map names '" + mapped->name + "' for " + kColumnNames[c] +
                     ", but the header has no such column (the header names: " + names + ")");
    field_column_[static_cast<size_t>(it - header_.begin())] = c;
    present[c] = true;
    scale_[static_cast<size_t>(c)] = mapped->scale;
    scaled_ |= mapped->scale != 1;
  }
  for (size_t f = 0; f < field_count_; ++f) {
    if (field_column_[f] >= 0) continue;
    for (int c = 0; c < kColumnCount; ++c) {
      if (map.columns[static_cast<size_t>(c)] || !same_name(header_[f], kColumnNames[c])) continue;
      if (present[c]) return at_line("column '" + header_[f] + "' appears twice");
      present[c] = true;
      field_column_[f] = c;
    }
  }
  if (!map.empty()) notes_.push_back(path_ + ": columns read as " + map.description());
  has_t_ = present[kT];
  if (!has_t_ && !options_.rate_hz)
    return at_line("missing column 't' (time in s; the header names: " + names +
                   "); add it, or give the sample rate");
  for (int c : {kGx, kGy, kGz})
    if (!present[c])
      return at_line("missing column '" + std::string(kColumnNames[c]) +
                     "' (°/s; the header names: " + names + ")");
  auto group = [&](int a, const char* what) -> Result<bool> {
    const int count = present[a] + present[a + 1] + present[a + 2];
    if (count != 0 && count != 3)
      return at_line(std::string("the ") + what + " needs all three columns " + kColumnNames[a] +
                     "," + kColumnNames[a + 1] + "," + kColumnNames[a + 2]);
    return count == 3;
  };
  auto accel = group(kAx, "accelerometer");
  if (!accel) return accel.error();
  auto mag = group(kMx, "magnetometer");
  if (!mag) return mag.error();
  channels_ = {*accel, *mag, present[kTemp]};
  for (int c = 0; c < kColumnCount; ++c) column_present_[static_cast<size_t>(c)] = present[c];
  held_.fill(kNoReading);
  return ok_status();
}

namespace {
// The sensor groups of a row, as the reader's slots: a group is read whole or not at all.
struct Group {
  int first, count;
  const char* what;
};
constexpr Group kGroups[] = {{CsvSampleReader::kGx, 3, "gyro"},
                             {CsvSampleReader::kAx, 3, "accelerometer"},
                             {CsvSampleReader::kMx, 3, "magnetometer"},
                             {CsvSampleReader::kTemp, 1, "temperature"}};
// "NaN", as a driver writes a reading it did not have: read as a missing reading, not a number.
bool is_nan_text(const char* p, const char* e) {
  if (p != e && (*p == '-' || *p == '+')) ++p;
  return e - p == 3 && (p[0] | 0x20) == 'n' && (p[1] | 0x20) == 'a' && (p[2] | 0x20) == 'n';
}
}  // namespace

Status CsvSampleReader::parse_fields(const char* b, const char* e, double* values,
                                     RowReadings& readings) const {
  // One pass over the characters: each wanted field is parsed where it stands, unwanted ones
  // are skipped; the error path re-reads the field to quote it. An empty (or NaN) wanted field
  // is remembered: a group of them is a reading the row does not have, and a row whose every
  // group is empty is another packet's (which has a time stamp too), skipped.
  const char* p = b;
  std::array<int, kColumnCount> empty_field{};  // 1-based field of an empty column, 0: a value
  readings = {};
  for (size_t field = 0;; ++field) {
    if (field >= field_count_)
      return at_line("more fields than the header's " + std::to_string(field_count_) + " columns");
    while (p != e && (*p == ' ' || *p == '\t')) ++p;
    const int column = field_column_[field];
    const char* fe = p;
    if (column >= 0)
      while (fe != e && *fe != ',') ++fe;
    const char* value_end = fe;
    while (value_end > p && (value_end[-1] == ' ' || value_end[-1] == '\t')) --value_end;
    if (column >= 0 && (p == value_end || is_nan_text(p, value_end))) {
      if (column == kT)
        return at_line("column 't' (field " + std::to_string(field + 1) + ") is " +
                       (p == value_end ? "empty" : "NaN") + ": every row needs its time");
      empty_field[static_cast<size_t>(column)] = static_cast<int>(field + 1);
      values[column] = kNoReading;
      p = fe;
    } else if (column >= 0) {
      double x = 0;
      const char* after = parse_double_prefix(p, e, x);
      if (after) {
        while (after != e && (*after == ' ' || *after == '\t')) ++after;
        if (after != e && *after != ',') after = nullptr;
      }
      if (!after || !std::isfinite(x))
        return at_line("column '" + std::string(kColumnNames[column]) + "' (field " +
                       std::to_string(field + 1) + "): '" + std::string(p, value_end) +
                       "' is not a finite number");
      p = after;
      values[column] = x;
    } else {
      while (p != e && *p != ',') ++p;
    }
    if (p == e) {
      const bool short_row = field + 1 < field_count_;
      bool any_empty = false;
      for (const int f : empty_field) any_empty |= f != 0;
      if (short_row && !any_empty)
        return at_line(std::to_string(field + 1) + " fields, but the header has " +
                       std::to_string(field_count_) + " columns");
      // A row cut short counts its missing wanted fields as empty.
      for (size_t f = field + 1; f < field_count_; ++f)
        if (const int c = field_column_[f]; c > kT) {
          empty_field[static_cast<size_t>(c)] = static_cast<int>(f + 1);
          values[c] = kNoReading;
        }
      break;
    }
    ++p;  // the comma
  }
  // Each group the header has: read whole, missing whole, or an error naming its empty column.
  bool any_read = false;
  for (size_t g = 0; g < std::size(kGroups); ++g) {
    const Group& group = kGroups[g];
    if (!column_present_[static_cast<size_t>(group.first)]) continue;
    int empty = 0, first_empty = 0;
    for (int c = group.first; c < group.first + group.count; ++c)
      if (empty_field[static_cast<size_t>(c)] != 0 && empty++ == 0) first_empty = c;
    if (empty == 0) {
      any_read = true;
      continue;
    }
    if (empty != group.count)
      return at_line(std::string("column '") + kColumnNames[first_empty] + "' (field " +
                     std::to_string(empty_field[static_cast<size_t>(first_empty)]) +
                     ") has no reading (empty or NaN) while the " + group.what +
                     "'s other columns have one: a sensor's reading needs all of its columns, "
                     "or none (a reading it did not have)");
    readings.missing[g] = true;
  }
  readings.none = !any_read;
  return ok_status();
}

Status CsvSampleReader::parse_row(const char* b, const char* e, Sample& s, bool& skipped) {
  double v[kColumnCount] = {};
  skipped = false;
  RowReadings readings;
  if (!plain_row_(b, e, {field_count_, field_column_.data()}, v)) {
    Status parsed = parse_fields(b, e, v, readings);
    if (!parsed) return parsed;
    if (readings.none) {
      ++skipped_rows_;
      skipped = true;
      return ok_status();
    }
  }
  if (scaled_)
    for (int c = 0; c < kColumnCount; ++c) {
      v[c] *= scale_[static_cast<size_t>(c)];
      if (!std::isfinite(v[c]) && !std::isnan(v[c]))
        return at_line("column '" + std::string(kColumnNames[c]) +
                       "': the value times the column map's scale is beyond any number");
    }
  const double t = has_t_ ? v[kT] : static_cast<double>(rows_) / *options_.rate_hz;
  if (rows_ + held_rows_ > 0 && t < raw_last_t_)
    return at_line("column 't': time goes backwards (" + std::to_string(t) + " s after " +
                   std::to_string(raw_last_t_) +
                   " s): the logger restarted or rows are out of order; keep one run, in time "
                   "order, per file");
  raw_last_t_ = t;
  for (size_t g = 0; g < std::size(kGroups); ++g) missing_counts_[g] += readings.missing[g];
  if (readings.missing[0]) {
    // Another sensor's reading without the gyro's (a log with a row per sensor): it goes with
    // the next row that has the gyro and lacks it.
    for (size_t g = 1; g < std::size(kGroups); ++g)
      if (!readings.missing[g])
        for (int c = kGroups[g].first; c < kGroups[g].first + kGroups[g].count; ++c)
          held_[static_cast<size_t>(c)] = v[c];
    ++held_rows_;
    skipped = true;
    return ok_status();
  }
  for (size_t g = 1; g < std::size(kGroups); ++g) {
    const Group& group = kGroups[g];
    if (!readings.missing[g] || !has_reading(held_[static_cast<size_t>(group.first)])) continue;
    for (int c = group.first; c < group.first + group.count; ++c)
      v[c] = std::exchange(held_[static_cast<size_t>(c)], kNoReading);
  }
  s.t_s = t;
  s.gyro_dps = {v[kGx], v[kGy], v[kGz]};
  s.accel_g = {v[kAx], v[kAy], v[kAz]};
  s.mag = {v[kMx], v[kMy], v[kMz]};
  s.temp_c = v[kTemp];
  ++rows_;
  return ok_status();
}

// "recorded/x-z-0.csv: the magnetometer has a reading in 250 of 1000 rows (…)", one per group
// that missed some: a sensor read at its own rate, or a driver that had nothing new.
std::vector<std::string> CsvSampleReader::missing_reading_notes() const {
  std::vector<std::string> notes;
  const int64_t all = rows_ + held_rows_;
  if (held_rows_ > 0)
    notes.push_back(path_ + ": " + std::to_string(held_rows_) +
                    " rows without the gyro's reading: their other sensors' readings go with "
                    "the next row that has it");
  for (size_t g = 1; g < std::size(kGroups); ++g) {
    const int64_t missing = missing_counts_[g];
    if (missing == 0 || !column_present_[static_cast<size_t>(kGroups[g].first)]) continue;
    notes.push_back(path_ + ": the " + kGroups[g].what + " has a reading in " +
                    std::to_string(all - missing) + " of " + std::to_string(all) +
                    " rows (read at its own rate; the others are missing readings: empty or "
                    "NaN)");
  }
  return notes;
}

Result<size_t> CsvSampleReader::read(std::span<Sample> out) {
  size_t n = 0;
  while (n < out.size()) {
    if (ready_pos_ == ready_.size()) {
      if (rows_done_) break;
      ready_.clear();
      ready_pos_ = 0;
      GYROCAL_TRY(read_rows(out.size() - n));
      continue;
    }
    const size_t k = std::min(out.size() - n, ready_.size() - ready_pos_);
    std::copy_n(ready_.begin() + static_cast<std::ptrdiff_t>(ready_pos_), k,
                out.begin() + static_cast<std::ptrdiff_t>(n));
    ready_pos_ += k;
    n += k;
  }
  if (n == 0) {
    Status units =
        has_t_ ? check_time_units(path_, options_, rows_, first_t_, last_t_, notes_) : ok_status();
    if (!units) return units.error();
  }
  return n;
}

Status CsvSampleReader::read_rows(size_t wanted) {
  const char *b, *e;
  const size_t before = ready_.size();
  while (ready_.size() < wanted && !rows_done_) {
    if (!next_line(b, e)) {
      if (read_errno_) return file_error(path_ + ": read error", read_errno_);
      retimer_.finish(ready_);
      rows_done_ = true;
      if (retimer_.repeated() > 0) notes_.push_back(repeated_stamp_note());
      if (skipped_rows_ > 0)
        notes_.push_back(path_ + ": " + std::to_string(skipped_rows_) +
                         " rows with every column read empty skipped (another packet's rows, "
                         "interleaved)");
      for (std::string& note : missing_reading_notes()) notes_.push_back(std::move(note));
      break;
    }
    if (b == e || *b == '#') continue;
    Sample s;
    const double stamp_before = raw_last_t_;
    bool skipped = false;
    Status parsed = parse_row(b, e, s, skipped);
    if (parsed && skipped) continue;
    if (!parsed && line_unterminated_) {
      notes_.push_back(parsed.error().message +
                       ": the file's last line, without a newline: left out (a log cut off "
                       "mid-line)");
      continue;
    }
    if (!parsed) return parsed;
    rows_since_stamp_ = rows_ > 1 && s.t_s == stamp_before ? rows_since_stamp_ + 1 : 0;
    if (static_cast<size_t>(rows_since_stamp_) >= kMaxRowsPerStamp)
      return at_line("column 't' stays at " + std::to_string(s.t_s) + " s for " +
                     std::to_string(kMaxRowsPerStamp) +
                     " rows: the time column does not advance; leave it out and give the "
                     "sample rate");
    retimer_.add(s, ready_);
  }
  if (ready_.size() > before) {
    if (!any_ready_) first_t_ = ready_[before].t_s;
    any_ready_ = true;
    last_t_ = ready_.back().t_s;
  }
  return ok_status();
}

std::string CsvSampleReader::repeated_stamp_note() const {
  char tick[96] = "";
  if (retimer_.tick_s())
    std::snprintf(tick, sizeof tick, ": the logger's clock ticks every %.3g s (%.3g rows a tick)",
                  *retimer_.tick_s(), *retimer_.rows_per_tick());
  return path_ + ": " + std::to_string(retimer_.repeated()) + " of " + std::to_string(rows_) +
         " rows repeat the time stamp of the row before" + tick +
         "; read as the clock's resolution, the samples timed on the line through its ticks";
}

// A t column in seconds says the rate; in milliseconds (a common logger default) it says a
// rate a thousand times lower. Refused: a t that conflicts with --rate (naming which way), or
// one whose increments are plainly milliseconds (5 or more "seconds" per sample: 200 Hz or
// slower logs written in ms). A slow log in seconds, 1 Hz for example, is valid; between
// 0.2 and 2 Hz it passes with a note naming the millisecond reading.
Status CsvSampleReader::check_time_units(const std::string& path, const CsvReadOptions& options,
                                         int64_t rows, double first_t_s, double last_t_s,
                                         std::vector<std::string>& notes) {
  if (rows < 2) return ok_status();
  const double span = last_t_s - first_t_s;
  if (!(span > 0))
    return bad_input(path + ": column 't' does not advance (all " + std::to_string(rows) +
                     " rows at " + std::to_string(first_t_s) +
                     " s): leave the column out and give the sample rate (docs/csv.md)");
  const double rate_hz = static_cast<double>(rows - 1) / span;
  char figures[96];
  std::snprintf(figures, sizeof figures, "%lld samples in %.6g s (%.3g Hz)",
                static_cast<long long>(rows), span, rate_hz);
  if (options.rate_hz) {
    const double declared = *options.rate_hz;
    if (std::abs(rate_hz / declared - 1) < 0.02) return ok_status();
    char rate[32];
    std::snprintf(rate, sizeof rate, "%.6g Hz", declared);
    if (std::abs(1000 * rate_hz / declared - 1) < 0.02)
      return bad_input(path + ": the t column puts " + figures + " against --rate " + rate +
                       ": t is in milliseconds; divide it by 1000 (or leave the column out)");
    return bad_input(path + ": the t column puts " + figures + " but --rate says " + rate +
                     ": drop --rate to use t, or correct it");
  }
  if (rate_hz > kMaxRateHz)
    return bad_input(path + ": the t column puts " + figures +
                     ": faster than any IMU samples; t must be in seconds: if it is in "
                     "microseconds, divide it by 1e6, in nanoseconds by 1e9 (docs/csv.md)");
  if (rate_hz < kMinRateHz)
    return bad_input(path + ": the t column puts " + figures +
                     ": t must be in seconds; if it is in milliseconds, divide it by 1000 "
                     "(docs/csv.md)");
  if (rate_hz < kNoteRateHz) {
    char note[160];
    std::snprintf(note, sizeof note,
                  "t read as seconds: %.3g Hz; if it is in milliseconds (a %.4g Hz log), "
                  "divide it by 1000",
                  rate_hz, 1000 * rate_hz);
    notes.push_back(path + ": " + note);
  }
  return ok_status();
}

}  // namespace gyrocal
