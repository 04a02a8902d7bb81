// The CSV formats alone, in memory: eleven-column rows as gyrocal's sessions write them, parsed
// by each plain-row parser this CPU runs (portable SWAR, SSE4.1), and formatted by the writer.
// Rows (samples) per second on one core; the parse of a whole run is in bench_run.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "io/formats/csv_writer.hpp"
#include "io/formats/plain_row.hpp"

namespace gyrocal {
namespace {

// Readings like a rotating step's: −200 °/s with noise, gravity, a turning field, temperature.
std::vector<Sample> readings(size_t n) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0, 1);
  std::vector<Sample> out(n);
  for (size_t i = 0; i < n; ++i) {
    Sample& s = out[i];
    s.t_s = static_cast<double>(i) * 0.001;
    s.gyro_dps = {-198.4 + 0.3 * noise(rng), 0.3 * noise(rng), 2 + 0.3 * noise(rng)};
    s.accel_g = {1 + 0.002 * noise(rng), 0.002 * noise(rng), 0.002 * noise(rng)};
    const double psi = 0.0035 * static_cast<double>(i);
    s.mag = {-33 * std::cos(psi) + noise(rng), 15 * std::sin(psi) + noise(rng), 20 + noise(rng)};
    s.temp_c = 24.025 + 1e-7 * static_cast<double>(i);
  }
  return out;
}

constexpr size_t kRows = 100000;

// The rows' text, written by the writer itself, without its header.
std::vector<std::string> rows_text() {
  const auto path = std::filesystem::temp_directory_path() / "gyrocal-bench-csv.csv";
  SampleCsvWriter writer;
  if (!writer.open(path.string(), {true, true, true})) return {};
  for (const Sample& s : readings(kRows))
    if (!writer.write(s)) return {};
  if (!writer.commit()) return {};
  std::vector<std::string> rows;
  std::FILE* f = std::fopen(path.string().c_str(), "r");
  char line[512];
  while (f && std::fgets(line, sizeof line, f)) rows.emplace_back(line);
  if (f) std::fclose(f);
  std::filesystem::remove(path);
  if (!rows.empty()) rows.erase(rows.begin());  // the header
  return rows;
}

void BM_ParsePlainRow(benchmark::State& state) {
  const auto parsers = plain_parsers();
  const auto index = static_cast<size_t>(state.range(0));
  if (index >= parsers.size()) {
    state.SkipWithError("this CPU has no such parser");
    return;
  }
  state.SetLabel(parsers[index].name);
  std::string text;
  std::vector<std::pair<size_t, size_t>> rows;  // offset, length without the newline
  for (const std::string& row : rows_text()) {
    rows.emplace_back(text.size(), row.size() - 1);
    text += row;
  }
  text.append(kRowPadding, '\0');
  const int columns[] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
  const PlainRowFormat format{std::size(columns), columns};
  double values[11];
  for (auto _ : state) {
    for (const auto& [offset, length] : rows) {
      const char* b = text.data() + offset;
      if (!parsers[index].row(b, b + length, format, values)) {
        state.SkipWithError("a row was declined");
        return;
      }
      benchmark::DoNotOptimize(values);
    }
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(rows.size()));
}
BENCHMARK(BM_ParsePlainRow)->DenseRange(0, 1)->ArgName("parser");

// A still log's rows as instrument loggers write them: t and three rates, six decimals.
std::string still_log_text(size_t n) {
  std::mt19937_64 rng(8);
  std::normal_distribution<double> noise(0, 0.1);
  std::string text;
  char row[128];
  for (size_t i = 0; i < n; ++i) {
    const int length =
        std::snprintf(row, sizeof row, "%.6f,%.6f,%.6f,%.6f\n", static_cast<double>(i) * 0.001,
                      noise(rng), noise(rng), noise(rng));
    text.append(row, static_cast<size_t>(length));
  }
  return text;
}

// Whole lines, each finding its own end (the parts' reader of a long log): the still log's
// four fields (range 1 = 0) or the sessions' eleven (1).
void BM_ParsePlainLine(benchmark::State& state) {
  const auto parsers = plain_parsers();
  const auto index = static_cast<size_t>(state.range(0));
  if (index >= parsers.size()) {
    state.SkipWithError("this CPU has no such parser");
    return;
  }
  const bool session_rows = state.range(1) != 0;
  state.SetLabel(std::string(parsers[index].name) +
                 (session_rows ? ", session rows" : ", still log"));
  std::string text;
  if (session_rows) {
    for (const std::string& row : rows_text()) text += row;
  } else {
    text = still_log_text(kRows);
  }
  const size_t length = text.size();
  text.append(kRowPadding, '\0');
  const int columns[] = {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10};
  const PlainRowFormat format{session_rows ? std::size(columns) : 4, columns};
  double values[11];
  int64_t rows = 0;
  for (auto _ : state) {
    const char* end = text.data() + length;
    for (const char* b = text.data(); b < end; ++rows) {
      b = parsers[index].line(b, end, format, values);
      if (!b) {
        state.SkipWithError("a line was declined");
        return;
      }
      benchmark::DoNotOptimize(values);
    }
  }
  state.SetItemsProcessed(rows);
}
BENCHMARK(BM_ParsePlainLine)->ArgsProduct({{0, 1}, {0, 1}})->ArgNames({"parser", "session"});

void BM_FormatRow(benchmark::State& state) {
  const auto samples = readings(kRows);
  const auto path = std::filesystem::temp_directory_path() / "gyrocal-bench-format.csv";
  for (auto _ : state) {
    SampleCsvWriter writer;
    if (!writer.open(path.string(), {true, true, true})) {
      state.SkipWithError("cannot write in the temporary directory");
      return;
    }
    for (const Sample& s : samples)
      if (!writer.write(s)) {
        state.SkipWithError("write failed");
        return;
      }
    writer.abandon();  // the formatting, not the disk
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(samples.size()));
}
BENCHMARK(BM_FormatRow);

}  // namespace
}  // namespace gyrocal
