// A whole record loaded for the noise analysis (io/formats/rate_log.hpp): read in parts at once,
// it is what the reader alone gives — the sums bit for bit, the samples, rate, gaps, notes, hash
// and errors — on every shape of file and for every count of parts; where a part meets what only
// the reader words (a repeated stamp, a number with an exponent, a bad field), the reader reads
// it.
#include "io/formats/rate_log.hpp"

#include <gtest/gtest.h>

#include <cstdio>
#include <functional>
#include <string>

#include "core/base/random.hpp"
#include "io/formats/column_map.hpp"
#include "tests/support/test_support.hpp"

namespace gyrocal {
namespace {

using testing::TempDir;
using testing::write_text;

// `rows` rows of t,gx,gy,gz,ax,ay,az at 100 Hz; `row(i, line)` may rewrite each line.
std::string record(int rows, const std::function<void(int, std::string&)>& edit = {}) {
  Random rng(7);
  std::string text = "t,gx,gy,gz,ax,ay,az\n";
  char line[160];
  for (int i = 0; i < rows; ++i) {
    std::snprintf(line, sizeof line, "%.3f,%.6f,%.6f,%.6f,%.6f,%.6f,%.6f", i / 100.0,
                  0.1 * rng.normal(), 0.1 * rng.normal() - 0.5, 0.1 * rng.normal(),
                  1e-3 * rng.normal(), 1e-3 * rng.normal(), 1 + 1e-3 * rng.normal());
    std::string l = line;
    if (edit) edit(i, l);
    text += l + "\n";
  }
  return text;
}

// Loads `path` by the reader alone and in 1, 2, 3 and 7 parts: the same outcome every time.
// Returns how many parts the largest count was read in (0: it fell back to the reader).
size_t expect_parts_read_as_the_reader(const std::string& path, const CsvReadOptions& options = {},
                                       NoiseSensor sensor = NoiseSensor::kGyro) {
  const auto alone = load_rate_log(path, options, {.sensor = sensor, .hash = true, .parts = 0});
  size_t parts_read = 0;
  for (size_t parts : {1, 2, 3, 7}) {
    SCOPED_TRACE("parts " + std::to_string(parts));
    const auto in_parts =
        load_rate_log(path, options, {.sensor = sensor, .hash = true, .parts = parts});
    EXPECT_EQ(alone.ok(), in_parts.ok());
    if (!alone.ok() || !in_parts.ok()) {
      if (!alone.ok() && !in_parts.ok()) {
        EXPECT_EQ(alone.error().message, in_parts.error().message);
      }
      continue;
    }
    EXPECT_EQ(alone->parts, 0u);
    EXPECT_EQ(in_parts->n, alone->n);
    EXPECT_EQ(in_parts->rate_hz, alone->rate_hz);
    EXPECT_EQ(in_parts->duration_s, alone->duration_s);
    EXPECT_EQ(in_parts->gaps, alone->gaps);
    EXPECT_EQ(in_parts->notes, alone->notes);
    EXPECT_EQ(in_parts->xxh3, alone->xxh3);
    EXPECT_NE(in_parts->xxh3, 0u);
    EXPECT_EQ(in_parts->has_accel, alone->has_accel);
    for (int a = 0; a < 3; ++a) EXPECT_TRUE(in_parts->sums[a] == alone->sums[a]) << "axis " << a;
    parts_read = in_parts->parts;
  }
  return parts_read;
}

TEST(RateLog, APlainRecordReadInPartsIsTheReadersBitForBit) {
  TempDir dir;
  write_text(dir / "still.csv", record(5000));
  EXPECT_EQ(expect_parts_read_as_the_reader(dir / "still.csv"), 7u);
  EXPECT_EQ(expect_parts_read_as_the_reader(dir / "still.csv", {}, NoiseSensor::kAccel), 7u);
  // Without its hash the log says 0, and a long file is read in parts unasked.
  const auto quick = load_rate_log(dir / "still.csv", {});
  ASSERT_TRUE(quick.ok());
  EXPECT_EQ(quick->xxh3, 0u);
}

TEST(RateLog, CommentsBlankLinesCrlfAndGapsAnywhere) {
  TempDir dir;
  write_text(dir / "still.csv", record(5000, [](int i, std::string& line) {
               if (i % 997 == 5) line = "# a note\n" + line;
               if (i % 1301 == 7) line = "\n" + line;
               if (i % 3 == 0) line += "\r";
             }));
  EXPECT_EQ(expect_parts_read_as_the_reader(dir / "still.csv"), 7u);
  // From row 100 on, every other sample missing: a gap at every interval, across every cut.
  write_text(dir / "gaps.csv", record(5000, [](int i, std::string& line) {
               if (i >= 100 && i % 2 == 1) line = "# the logger lost a sample";
             }));
  EXPECT_EQ(expect_parts_read_as_the_reader(dir / "gaps.csv"), 7u);
  const auto log = load_rate_log(dir / "gaps.csv", {},
                                 {.sensor = NoiseSensor::kGyro, .hash = false, .parts = 3});
  ASSERT_TRUE(log.ok());
  EXPECT_EQ(log->gaps, 2449);
  // The last line without its newline, and with blank lines after the last row.
  std::string text = record(5000);
  text.pop_back();
  write_text(dir / "unterminated.csv", text);
  EXPECT_EQ(expect_parts_read_as_the_reader(dir / "unterminated.csv"), 7u);
  write_text(dir / "trailing.csv", text + "\n\n\n");
  EXPECT_EQ(expect_parts_read_as_the_reader(dir / "trailing.csv"), 7u);
}

TEST(RateLog, NoTimeColumnAndAColumnMapWithUnits) {
  TempDir dir;
  std::string text = "gx,gy,gz\n";
  Random rng(3);
  for (int i = 0; i < 3000; ++i)
    text += std::to_string(0.1 * rng.normal()) + "," + std::to_string(rng.normal()) + ",0.5\n";
  write_text(dir / "untimed.csv", text);
  CsvReadOptions rate;
  rate.rate_hz = 200;
  EXPECT_EQ(expect_parts_read_as_the_reader(dir / "untimed.csv", rate), 7u);
  // Timed by the row index, a blank line or a comment moves every later row's time: the parts
  // cannot know where their rows start, and the reader reads the record itself.
  const size_t middle = text.find('\n', text.size() / 2) + 1;
  write_text(dir / "untimed_blank.csv",
             text.substr(0, middle) + "\n# a pause\n" + text.substr(middle));
  EXPECT_EQ(expect_parts_read_as_the_reader(dir / "untimed_blank.csv", rate), 0u);

  text = "stamp_ms,wx,wy,wz\n";
  for (int i = 0; i < 3000; ++i)
    text += std::to_string(5 * i) + "," + std::to_string(0.01 * rng.normal()) + ",-0.25," +
            std::to_string(1e-3 * rng.normal()) + "\n";
  write_text(dir / "mapped.csv", text);
  auto map = parse_column_map("t=stamp_ms:ms;gx=wx:rad/s;gy=wy:rad/s;gz=wz:rad/s");
  ASSERT_TRUE(map.ok());
  CsvReadOptions mapped;
  mapped.columns = *map;
  EXPECT_EQ(expect_parts_read_as_the_reader(dir / "mapped.csv", mapped), 7u);

  // A column the noise does not read, scaled beyond any number at one row: the reader's error.
  text = "t,gx,gy,gz,mx,my,mz\n";
  for (int i = 0; i < 3000; ++i)
    text +=
        std::to_string(i / 100.0) + ",0.1,0.2,0.3," + (i == 2000 ? "99999999.5" : "1.5") + ",2,3\n";
  write_text(dir / "huge.csv", text);
  auto huge_map = parse_column_map("mx=mx:1e301");
  ASSERT_TRUE(huge_map.ok()) << huge_map.error().message;
  CsvReadOptions huge;
  huge.columns = *huge_map;
  EXPECT_EQ(expect_parts_read_as_the_reader(dir / "huge.csv", huge), 0u);
  EXPECT_FALSE(load_rate_log(dir / "huge.csv", huge).ok());
}

// What a part leaves to the reader: the outcome is still the reader's, notes and errors alike.
TEST(RateLog, WhatOnlyTheReaderWordsIsReadByIt) {
  TempDir dir;
  const std::vector<std::pair<std::string, std::function<void(int, std::string&)>>> cases = {
      {"repeated stamp",
       [](int i, std::string& l) {
         if (i == 4000) l.replace(0, l.find(','), "39.990");
       }},
      {"exponent",
       [](int i, std::string& l) {
         if (i == 3500) l.replace(l.rfind(',') + 1, std::string::npos, "1.0e0");
       }},
      {"backwards",
       [](int i, std::string& l) {
         if (i == 4200) l.replace(0, l.find(','), "1.000");
       }},
      {"not a number",
       [](int i, std::string& l) {
         if (i == 2600) l.replace(l.find(',') + 1, 3, "abc");
       }},
      {"empty field",
       [](int i, std::string& l) {
         if (i == 4700) l.erase(l.rfind(',') + 1);
       }},
      {"spaces",
       [](int i, std::string& l) {
         if (i == 3100) l.insert(l.find(',') + 1, " ");
       }},
  };
  for (const auto& [name, edit] : cases) {
    SCOPED_TRACE(name);
    write_text(dir / "edited.csv", record(5000, edit));
    EXPECT_EQ(expect_parts_read_as_the_reader(dir / "edited.csv"), 0u);
  }
}

}  // namespace
}  // namespace gyrocal
