// The fuzz targets: one function per parser of outside input, each taking arbitrary bytes.
// Each must return 0 for every input, never crash, and abort (FUZZ_CHECK) when a property
// every valid input has is broken. libFuzzer drives them (tests/fuzz/libfuzzer_main.cpp,
// scripts/fuzz); the test suite replays their corpora and every crash ever found
// (tests/fuzz/corpus/<target>/, tests/fuzz/regressions/<target>/) through test_fuzz_regressions.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <span>
#include <string>
#include <string_view>

namespace gyrocal::fuzz {

#define FUZZ_CHECK(condition)                                                               \
  do {                                                                                      \
    if (!(condition)) {                                                                     \
      std::fprintf(stderr, "%s:%d: property broken: %s\n", __FILE__, __LINE__, #condition); \
      std::abort();                                                                         \
    }                                                                                       \
  } while (0)

using Target = int (*)(const uint8_t* data, size_t size);

int csv_file(const uint8_t* data, size_t size);
int csv_row(const uint8_t* data, size_t size);
int column_map(const uint8_t* data, size_t size);
int noise_log(const uint8_t* data, size_t size);
int rate_log_parts(const uint8_t* data, size_t size);
int plan_toml(const uint8_t* data, size_t size);
int session_json(const uint8_t* data, size_t size);
int source_spec(const uint8_t* data, size_t size);
int serial_line(const uint8_t* data, size_t size);
int hid_descriptor(const uint8_t* data, size_t size);
int hid_reports(const uint8_t* data, size_t size);
int vendor_layout(const uint8_t* data, size_t size);
int hex_text(const uint8_t* data, size_t size);
int ulog(const uint8_t* data, size_t size);
int ros1_bag(const uint8_t* data, size_t size);
int mcap(const uint8_t* data, size_t size);
int segments_file(const uint8_t* data, size_t size);
int step_finder(const uint8_t* data, size_t size);

struct NamedTarget {
  const char* name;
  Target run;
};
inline constexpr NamedTarget kTargets[] = {
    {"csv_file", csv_file},
    {"csv_row", csv_row},
    {"column_map", column_map},
    {"noise_log", noise_log},
    {"rate_log_parts", rate_log_parts},
    {"plan_toml", plan_toml},
    {"session_json", session_json},
    {"source_spec", source_spec},
    {"serial_line", serial_line},
    {"hid_descriptor", hid_descriptor},
    {"hid_reports", hid_reports},
    {"vendor_layout", vendor_layout},
    {"hex_text", hex_text},
    {"ulog", ulog},
    {"ros1_bag", ros1_bag},
    {"mcap", mcap},
    {"segments_file", segments_file},
    {"step_finder", step_finder},
};

// The input as text.
inline std::string_view text_of(const uint8_t* data, size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}
// Two inputs in one: the first part up to the first "\n--\n", the second after it (empty
// when there is no such line).
struct Parts {
  std::string_view first, second;
};
inline Parts split_parts(std::string_view text) {
  const size_t at = text.find("\n--\n");
  if (at == std::string_view::npos) return {text, {}};
  return {text.substr(0, at), text.substr(at + 4)};
}
// Writes `content` to a file of this name in a scratch directory of this process's own, and
// gives its path.
std::string scratch_file(const std::string& name, std::string_view content);
// The scratch directory itself (created once).
const std::string& scratch_dir();

}  // namespace gyrocal::fuzz
