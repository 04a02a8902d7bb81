#include "io/formats/rate_log.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <future>
#include <system_error>
#include <thread>

#include "core/timing/sample_timing.hpp"
#include "io/files/content_hash.hpp"
#include "io/files/huge_pages.hpp"
#include "io/formats/csv_parts.hpp"
#include "io/formats/csv_reader.hpp"

namespace gyrocal {

namespace {
// What either way of reading leaves for the log: the running sums, the samples' timing, the
// reader's notes and the file's hash.
struct Columns {
  std::array<SumArray, 3> sums;
  SampleTiming timing;
  std::vector<std::string> notes;
  uint64_t xxh3 = 0;
  size_t parts = 0;
};

using Column = CsvSampleReader::Column;

// Samples onto the running sums of one group's readings (`offset`: the first reading, which
// keeps the sums small).
void add_samples(Columns& out, Eigen::Vector3d Sample::*column, const Sample* samples, size_t n,
                 double offset[3]) {
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d& v = samples[i].*column;
    if (!has_reading(v)) continue;  // the sensor read at its own rate: not in this row
    if (out.sums[0].empty())
      for (int a = 0; a < 3; ++a) {
        offset[a] = v[a];
        out.sums[a].push_back(0.0);
      }
    for (int a = 0; a < 3; ++a) out.sums[a].push_back(out.sums[a].back() + (v[a] - offset[a]));
    out.timing.add(samples[i].t_s);
  }
}

// The log from its sums: the rate (given, or from the times) and its duration; an error for
// fewer than three samples or times that do not advance.
Result<RateLog> finish(Columns&& columns, std::optional<double> rate_hz, const std::string& path) {
  const SampleTiming& timing = columns.timing;
  if (timing.count() < 3) return bad_input(path + ": fewer than three samples");
  RateLog log;
  log.rate_hz = rate_hz.value_or(timing.rate_hz());
  if (!(log.rate_hz > 0))
    return bad_input(path + ": the time column does not advance; give the rate with --rate");
  log.sums = std::move(columns.sums);
  log.n = timing.count();
  log.duration_s = static_cast<double>(log.n) / log.rate_hz;
  log.gaps = timing.gaps();
  log.notes = std::move(columns.notes);
  log.parts = columns.parts;
  return log;
}

// The reader alone, a block of samples at a time.
Result<Columns> read_sequentially(CsvSampleReader& reader, Column first, double rate_hz,
                                  uint64_t file_bytes) {
  Columns out;
  out.timing = SampleTiming(rate_hz);
  Eigen::Vector3d Sample::*const column =
      first == Column::kAx ? &Sample::accel_g : &Sample::gyro_dps;
  std::vector<Sample> buffer(8192);
  double offset[3] = {0, 0, 0};  // the first sample: keeps the sums small
  for (bool first_block = true;; first_block = false) {
    auto n = reader.read(buffer);
    if (!n) return n.error();
    if (*n == 0) break;
    if (first_block) {
      // Reserve for the whole file from the first rows' length: no regrowth, no doubled peak.
      const double rows = file_bytes == 0 || reader.bytes_consumed() == 0
                              ? static_cast<double>(*n)
                              : static_cast<double>(*n) * static_cast<double>(file_bytes) /
                                    static_cast<double>(reader.bytes_consumed());
      for (auto& axis : out.sums) {
        axis.reserve(static_cast<size_t>(rows * 1.02) + 16);
        ask_for_huge_pages(axis.data(), axis.capacity() * sizeof(double));
      }
    }
    add_samples(out, column, buffer.data(), *n, offset);
  }
  out.notes = reader.notes();
  out.xxh3 = reader.content_hash();
  return out;
}

// The next row in the lines [b, e), without its terminator, b moved past it; false at their
// end. Blank lines and comments, which the reader skips, are passed over.
bool next_row(const char*& b, const char* e, const char*& row, const char*& row_end) {
  while (b < e) {
    const char* nl = static_cast<const char*>(std::memchr(b, '\n', static_cast<size_t>(e - b)));
    row = b;
    row_end = nl ? nl : e;
    b = nl ? nl + 1 : e;
    if (row_end > row && row_end[-1] == '\r') --row_end;
    if (row_end > row && *row != '#') return true;
  }
  return false;
}

// A row parsed into gyrocal's slots (the ones its fields fill), scaled to gyrocal's units: a
// value that its scale takes beyond any number is the reader's to word.
bool scale_plain(const CsvSampleReader::Layout& layout, double* v) {
  if (!layout.scaled) return true;
  for (size_t f = 0; f < layout.format.field_count; ++f) {
    const int c = layout.format.field_column[f];
    if (c < 0) continue;
    v[c] *= layout.scale[static_cast<size_t>(c)];
    if (!std::isfinite(v[c])) return false;
  }
  return true;
}

// A part's rows as samples, in order: each parsed, timed (its t, or its index over the rate)
// and later than the one before — a repeated stamp is for the retimer, a backward one an error.
struct PlainSamples {
  const CsvSampleReader::Layout& layout;
  PlainParser parse;
  double rate_hz;
  double last_t = -HUGE_VAL;
  bool ended = false;  // the last call found no row left, only blank lines or comments

  // The next row of the lines [b, e), b moved past it, as sample `index` of the record: its
  // time, its values in v. Nullopt where the reader must decide, or `ended`.
  std::optional<double> next(const char*& b, const char* e, int64_t index, double* v) {
    ended = false;
    if (const char* next_line = parse.line(b, e, layout.format, v)) {
      b = next_line;  // the usual case: a plain row, its end found in the same loads
    } else {
      const char *row, *row_end;
      if (!next_row(b, e, row, row_end)) {
        ended = true;
        return std::nullopt;
      }
      if (!parse.row(row, row_end, layout.format, v)) return std::nullopt;
    }
    if (!scale_plain(layout, v)) return std::nullopt;
    const double t = layout.has_t ? v[Column::kT] : static_cast<double>(index) / rate_hz;
    if (!(t > last_t)) return std::nullopt;
    return last_t = t;
  }
};

// One part's rows, written as differences from the first sample.
struct PartResult {
  int64_t start = 0;  // the rows before the part's: an upper bound, its lines
  int64_t rows = 0;
  SampleTiming timing;
  bool plain = true;
};

// Counting a part's lines costs about this share of parsing them (the cut balances the two).
constexpr double kCountShare = 0.2;

// The record's first rows, read before the parts: the offset every sum is taken from, the
// timing the later parts are judged by, and the length of a row, for the arrays' size.
struct FirstRows {
  double offset[3] = {0, 0, 0};
  SampleTiming timing;
  double bytes_per_row = 0;
};

std::optional<FirstRows> first_rows(const CsvSampleReader::Layout& layout, const PlainParser& parse,
                                    double rate_hz, const CsvPart& part, Column first) {
  FirstRows out{{0, 0, 0}, SampleTiming(rate_hz), 0};
  CsvPartReader head(layout.fd, part);
  const char *b, *e;
  if (!head.next_lines(b, e)) return std::nullopt;
  out.bytes_per_row = static_cast<double>(e - b) / static_cast<double>(newlines_in(b, e) + 1);
  PlainSamples samples{layout, parse, rate_hz};
  for (int64_t i = 0; i <= SampleTiming::kWarmUp && b < e; ++i) {
    double v[Column::kColumnCount] = {};
    const auto t = samples.next(b, e, i, v);
    if (!t) {
      if (samples.ended) break;
      return std::nullopt;
    }
    out.timing.add(*t);
    if (i == 0)
      for (int a = 0; a < 3; ++a) out.offset[a] = v[first + a];
  }
  if (out.timing.count() <= SampleTiming::kWarmUp || out.timing.coarse()) return std::nullopt;
  return out;
}

// The parts read at once, each by a thread that writes its rows into the shared arrays at the
// index its part starts from. Part k starts after part k − 1's start and lines (at most one row
// a line; join_parts moves the parts together where blank lines or comments left room), passed
// on from thread to thread.
class PartReading {
 public:
  PartReading(const CsvSampleReader::Layout& layout, const PlainParser& parse, double rate_hz,
              const std::vector<CsvPart>& parts, const FirstRows& head, Column first, Columns& out,
              size_t capacity)
      : layout_(layout),
        parse_(parse),
        rate_hz_(rate_hz),
        parts_(parts),
        head_(head),
        first_(first),
        out_(out),
        capacity_(capacity),
        starts_(parts.size()) {
    for (auto& promise : starts_) start_of_.push_back(promise.get_future());
    starts_[0].set_value(0);
  }

  PartResult read(size_t k) {
    PartResult result;
    if (k > 0) {
      const auto lines = count_newlines(layout_.fd, parts_[k - 1]);
      const auto before = start_of_[k - 1].get();
      const std::optional<int64_t> start =
          lines && before ? std::optional(*before + *lines) : std::nullopt;
      starts_[k].set_value(start);
      if (!start) {
        result.plain = false;
        return result;
      }
      result.start = *start;
    }
    result.timing = k == 0 ? SampleTiming(rate_hz_) : head_.timing.continued();
    CsvPartReader lines(layout_.fd, parts_[k]);
    double* to[3] = {out_.sums[0].data(), out_.sums[1].data(), out_.sums[2].data()};
    int64_t index = result.start + 1;  // sums[0] is the first sample's: 0
    const auto limit = static_cast<int64_t>(capacity_) - 1;
    PlainSamples samples{layout_, parse_, rate_hz_};
    double sum[3] = {0, 0, 0};
    const char *b, *e;
    while (lines.next_lines(b, e)) {
      while (b < e) {
        double v[Column::kColumnCount];  // the slots read are the parsed ones
        const auto t = index <= limit ? samples.next(b, e, index - 1, v) : std::nullopt;
        if (!t) {
          if (samples.ended) break;
          result.plain = false;
          return result;
        }
        result.timing.add(*t);
        if (k == 0) {  // the first part's sums at once, in the reader's order of additions
          for (int a = 0; a < 3; ++a) to[a][index] = (sum[a] += v[first_ + a] - head_.offset[a]);
        } else {
          for (int a = 0; a < 3; ++a) to[a][index] = v[first_ + a] - head_.offset[a];
        }
        ++index;
      }
    }
    result.rows = index - 1 - result.start;
    result.plain = !lines.failed();
    return result;
  }

 private:
  const CsvSampleReader::Layout& layout_;
  const PlainParser& parse_;
  double rate_hz_;
  const std::vector<CsvPart>& parts_;
  const FirstRows& head_;
  Column first_;
  Columns& out_;
  size_t capacity_;
  std::vector<std::promise<std::optional<int64_t>>> starts_;
  std::vector<std::future<std::optional<int64_t>>> start_of_;
};

// The parts' rows moved together and their timings joined, in order: the rows in all, or
// nothing where a part was not plain or its timing does not continue the one before. A record
// without a t column is timed by its row index, which a part after blank lines or comments
// took from its line count: those times are not the reader's, and it reads the record itself.
std::optional<int64_t> join_parts(const std::vector<PartResult>& results, bool timed_by_index,
                                  Columns& out) {
  int64_t rows = 0;
  for (size_t k = 0; k < results.size(); ++k) {
    const PartResult& result = results[k];
    if (!result.plain || (timed_by_index && result.start != rows)) return std::nullopt;
    if (k == 0) {
      out.timing = result.timing;
    } else if (!out.timing.append(result.timing)) {
      return std::nullopt;
    }
    if (result.start != rows)
      for (auto& axis : out.sums)
        std::memmove(axis.data() + rows + 1, axis.data() + result.start + 1,
                     static_cast<size_t>(result.rows) * sizeof(double));
    rows += result.rows;
  }
  return rows;
}

// The later parts' running sums, on from the first part's (`summed` rows), in the reader's
// order of additions: the very values it gives; each axis on a thread of its own.
void sum_later_parts(Columns& out, int64_t rows, int64_t summed) {
  std::vector<std::future<void>> summing;
  for (auto& axis : out.sums)
    summing.push_back(std::async(std::launch::async, [&axis, rows, summed] {
      axis[0] = 0;
      for (int64_t i = summed + 1; i <= rows; ++i) axis[i] += axis[i - 1];
      axis.resize(static_cast<size_t>(rows) + 1);
    }));
  for (auto& s : summing) s.get();
}

// The parts at once; nullopt where they cannot give what the reader alone would (a row that
// is not plain, a repeated or backward stamp, a coarse clock, a read that fails, an error to
// word), and the caller then reads the file with the reader.
std::optional<Columns> read_in_parts(const CsvSampleReader& reader, const CsvReadOptions& options,
                                     Column first, uint64_t file_bytes, size_t part_count,
                                     bool with_hash) {
  const CsvSampleReader::Layout layout = reader.layout();
  if (layout.separator != ',' || file_bytes <= layout.data_begin) return std::nullopt;
  const PlainParser parse = plain_parser();
  const double rate_hz = options.rate_hz.value_or(0);
  // Part k is read by a thread that first counts part k − 1's lines (where part k starts), so
  // the first part, whose thread counts nothing, is the largest: p_k = p_0 − ρ·p_(k−1).
  std::vector<double> shares{1.0};
  for (size_t k = 1; k < part_count; ++k) shares.push_back(1.0 - kCountShare * shares.back());
  auto parts = cut_into_parts(layout.fd, layout.data_begin, file_bytes, shares);
  if (!parts) return std::nullopt;
  const std::optional<FirstRows> head = first_rows(layout, parse, rate_hz, parts->front(), first);
  if (!head) return std::nullopt;

  // Room for half again the rows the first block's length says: reserved, not touched (the
  // pages are the kernel's until written). A record whose rows shrink further than that is
  // left to the reader.
  Columns out;
  const double estimate = static_cast<double>(file_bytes - layout.data_begin) / head->bytes_per_row;
  const auto capacity = static_cast<size_t>(1.5 * estimate) + 64;
  for (auto& axis : out.sums) {
    axis.resize(capacity);
    ask_for_huge_pages(axis.data(), capacity * sizeof(double));
  }

  PartReading reading(layout, parse, rate_hz, *parts, *head, first, out, capacity);
  std::vector<std::future<PartResult>> reads;
  for (size_t k = 0; k < parts->size(); ++k)
    reads.push_back(std::async(std::launch::async, [&reading, k] { return reading.read(k); }));
  // The hash of every byte, beside them.
  const std::optional<Result<uint64_t>> digest =
      with_hash ? std::optional(hash_file(layout.fd, reader.path())) : std::nullopt;
  std::vector<PartResult> results;
  for (auto& part : reads) results.push_back(part.get());
  if (digest && !*digest) return std::nullopt;
  if (digest) out.xxh3 = **digest;

  const std::optional<int64_t> rows = join_parts(results, !layout.has_t, out);
  if (!rows || out.timing.coarse() || *rows < 1) return std::nullopt;
  sum_later_parts(out, *rows, results.front().rows);

  out.parts = parts->size();
  out.notes = reader.notes();
  if (layout.has_t) {
    // The end-of-file check of the t column: its error is the reader's to word.
    if (!CsvSampleReader::check_time_units(reader.path(), options, *rows, out.timing.t_first_s(),
                                           out.timing.t_last_s(), out.notes))
      return std::nullopt;
  }
  return out;
}
}  // namespace

const char* to_string(NoiseSensor sensor) {
  return sensor == NoiseSensor::kAccel ? "accel" : "gyro";
}

Result<RateLog> load_rate_log(const std::string& path, const CsvReadOptions& options,
                              const RateLogReading& reading) {
  const std::optional<size_t> parts = reading.parts;
  const std::optional<double> rate_hz = options.rate_hz;
  if (rate_hz && !(*rate_hz > 0)) return bad_input("--rate must be > 0");
  auto reader = CsvSampleReader::open(path, options);
  if (!reader) return reader.error();
  const bool accel = reading.sensor == NoiseSensor::kAccel;
  if (accel && !reader->channels().accel)
    return bad_input(path +
                     ": no accelerometer columns (ax, ay, az, in g): the accelerometer's noise "
                     "needs them (map a log's own with --columns, docs/csv.md)");
  const Column first = accel ? Column::kAx : Column::kGx;
  std::error_code ec;
  const uint64_t bytes = std::filesystem::file_size(path, ec);
  const uint64_t file_bytes = ec ? 0 : bytes;
  const size_t part_count = parts ? *parts
                            : file_bytes >= kPartsFromBytes
                                ? std::clamp<size_t>(std::thread::hardware_concurrency(), 1, 16)
                                : 0;
  std::optional<Columns> columns;
  if (part_count > 0) {
    try {
      columns = read_in_parts(*reader, options, first, file_bytes, part_count, reading.hash);
    } catch (const std::system_error&) {  // no thread to be had: the reader alone
    }
  }
  if (!columns) {
    auto read = read_sequentially(*reader, first, rate_hz.value_or(0), file_bytes);
    if (!read) return read.error();
    columns = std::move(*read);
  }
  const uint64_t xxh3 = columns->xxh3;
  auto log = finish(std::move(*columns), rate_hz, path);
  if (!log) return log.error();
  log->xxh3 = reading.hash ? xxh3 : 0;
  log->has_accel = reader->channels().accel;
  return log;
}

struct RateLogBuilder::Sums {
  Columns columns;
  double offset[3] = {0, 0, 0};
};

RateLogBuilder::RateLogBuilder(NoiseSensor sensor, std::optional<double> rate_hz)
    : sums_(std::make_unique<Sums>()),
      column_(sensor == NoiseSensor::kAccel ? &Sample::accel_g : &Sample::gyro_dps),
      rate_hz_(rate_hz) {
  sums_->columns.timing = SampleTiming(rate_hz.value_or(0));
}
RateLogBuilder::~RateLogBuilder() = default;
RateLogBuilder::RateLogBuilder(RateLogBuilder&&) noexcept = default;

void RateLogBuilder::reserve(size_t samples) {
  for (auto& axis : sums_->columns.sums) {
    axis.reserve(samples + 1);
    ask_for_huge_pages(axis.data(), axis.capacity() * sizeof(double));
  }
}

void RateLogBuilder::add(const Sample& sample) {
  add_samples(sums_->columns, column_, &sample, 1, sums_->offset);
}

Result<RateLog> RateLogBuilder::finish(bool has_accel, const std::string& what) && {
  if (rate_hz_ && !(*rate_hz_ > 0)) return bad_input("--rate must be > 0");
  auto log = gyrocal::finish(std::move(sums_->columns), rate_hz_, what);
  if (!log) return log.error();
  log->has_accel = has_accel;
  return log;
}

}  // namespace gyrocal
