#include "io/formats/rate_log.hpp"

#include <sys/mman.h>

#include <cstdint>
#include <filesystem>

#include "core/timing/sample_timing.hpp"
#include "io/formats/csv_reader.hpp"

namespace gyrocal {

namespace {
// A long record's arrays are hundreds of megabytes touched once, in order: 2 MiB pages make
// their first touch ~500 times fewer page faults. Advice only: ignored where unsupported.
void ask_for_huge_pages(void* data, size_t bytes) {
  constexpr uintptr_t kHuge = uintptr_t{2} << 20;
  const auto begin = (reinterpret_cast<uintptr_t>(data) + kHuge - 1) & ~(kHuge - 1);
  const auto end = (reinterpret_cast<uintptr_t>(data) + bytes) & ~(kHuge - 1);
  if (end > begin) ::madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
}
}  // namespace

const char* to_string(NoiseSensor sensor) {
  return sensor == NoiseSensor::kAccel ? "accel" : "gyro";
}

Result<RateLog> load_rate_log(const std::string& path, const CsvReadOptions& options,
                              NoiseSensor sensor) {
  const std::optional<double> rate_hz = options.rate_hz;
  if (rate_hz && !(*rate_hz > 0)) return bad_input("--rate must be > 0");
  auto reader = CsvSampleReader::open(path, options);
  if (!reader) return reader.error();
  const bool accel = sensor == NoiseSensor::kAccel;
  if (accel && !reader->channels().accel)
    return bad_input(path +
                     ": no accelerometer columns (ax, ay, az, in g): the accelerometer's noise "
                     "needs them (map a log's own with --columns, docs/csv.md)");
  // Which columns, chosen once: the loop below is the record's one pass.
  Eigen::Vector3d Sample::*const column = accel ? &Sample::accel_g : &Sample::gyro_dps;
  RateLog log;
  std::error_code ec;
  const auto bytes = std::filesystem::file_size(path, ec);
  SampleTiming timing(rate_hz.value_or(0));
  std::vector<Sample> buffer(8192);
  double offset[3] = {0, 0, 0};  // the first sample: keeps the sums small
  for (bool first = true;; first = false) {
    auto n = reader->read(buffer);
    if (!n) return n.error();
    if (*n == 0) break;
    if (first) {
      // Reserve for the whole file from the first rows' length: no regrowth, no doubled peak.
      const double rows = ec || reader->bytes_consumed() == 0
                              ? static_cast<double>(*n)
                              : static_cast<double>(*n) * static_cast<double>(bytes) /
                                    static_cast<double>(reader->bytes_consumed());
      for (auto& axis : log.sums) {
        axis.reserve(static_cast<size_t>(rows * 1.02) + 16);
        ask_for_huge_pages(axis.data(), axis.capacity() * sizeof(double));
      }
      for (int a = 0; a < 3; ++a) {
        offset[a] = (buffer[0].*column)[a];
        log.sums[a].push_back(0.0);
      }
    }
    for (size_t i = 0; i < *n; ++i) {
      for (int a = 0; a < 3; ++a)
        log.sums[a].push_back(log.sums[a].back() + ((buffer[i].*column)[a] - offset[a]));
      timing.add(buffer[i].t_s);
    }
  }
  if (timing.count() < 3) return bad_input(path + ": fewer than three samples");
  log.rate_hz = rate_hz.value_or(timing.rate_hz());
  if (!(log.rate_hz > 0))
    return bad_input(path + ": the time column does not advance; give the rate with --rate");
  log.n = timing.count();
  log.duration_s = static_cast<double>(log.n) / log.rate_hz;
  log.gaps = timing.gaps();
  log.notes = reader->notes();
  log.xxh3 = reader->content_hash();
  log.has_accel = reader->channels().accel;
  return log;
}

}  // namespace gyrocal
