#include "io/formats/segments_file.hpp"

#include <fmt/format.h>

#include <cmath>
#include <map>
#include <sstream>

#include "core/base/text.hpp"
#include "io/files/atomic_file.hpp"
#include "io/formats/number_parse.hpp"

namespace gyrocal {

namespace {

std::string trimmed(std::string s) {
  const auto first = s.find_first_not_of(" \t\r");
  if (first == std::string::npos) return "";
  return s.substr(first, s.find_last_not_of(" \t\r") - first + 1);
}

std::vector<std::string> fields_of(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream in(line);
  for (std::string f; std::getline(in, f, ',');) out.push_back(trimmed(f));
  if (!line.empty() && line.back() == ',') out.push_back("");
  return out;
}

std::optional<double> number_of(const std::string& text) {
  double v = 0;
  const char* end = text.data() + text.size();
  if (text.empty() || parse_double_prefix(text.data(), end, v) != end || !std::isfinite(v))
    return std::nullopt;
  return v;
}

}  // namespace

Result<std::vector<Segment>> parse_segments(const std::string& text, const std::string& path) {
  std::vector<Segment> out;
  std::stringstream in(text);
  bool header = false;
  int line_no = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_no;
    line = trimmed(line);
    if (line.empty() || line[0] == '#') continue;
    const std::vector<std::string> f = fields_of(line);
    if (!header) {
      if (f != std::vector<std::string>{"step", "start_s", "end_s"})
        return bad_input(fmt::format("{} line {}: the header must be step,start_s,end_s, not '{}'",
                                     path, line_no, line));
      header = true;
      continue;
    }
    if (f.size() != 3)
      return bad_input(fmt::format(
          "{} line {}: {} fields; a row is step,start_s,end_s (seconds from the recording's "
          "start)",
          path, line_no, f.size()));
    const auto start = number_of(f[1]), end = number_of(f[2]);
    if (!start || !end)
      return bad_input(fmt::format("{} line {}: '{}' is not a number of seconds", path, line_no,
                                   !start ? f[1] : f[2]));
    if (f[0].empty()) return bad_input(fmt::format("{} line {}: no step id", path, line_no));
    if (!(*start >= 0 && *end > *start))
      return bad_input(fmt::format(
          "{} line {}: step {} from {:g} s to {:g} s: a segment starts at 0 s or later and ends "
          "after it starts",
          path, line_no, f[0], *start, *end));
    out.push_back({f[0], *start, *end});
  }
  if (!header) return bad_input(path + ": empty; a segments file starts with step,start_s,end_s");
  return out;
}

Result<std::vector<Segment>> read_segments_file(const std::string& path) {
  auto text = read_file(path);
  if (!text) return text.error();
  return parse_segments(*text, path);
}

Result<std::vector<Segment>> segments_for_plan(const std::vector<Segment>& segments,
                                               const Plan& plan, const std::string& path) {
  std::map<std::string, const Segment*> by_step;
  std::vector<std::string> ids;
  for (const Step& s : plan.steps) ids.push_back(s.id);
  for (const Segment& s : segments) {
    if (std::find(ids.begin(), ids.end(), s.step) == ids.end())
      return bad_input(fmt::format("{}: step {} is not in plan '{}' (its steps: {})", path, s.step,
                                   plan.name, joined(ids)));
    if (!by_step.emplace(s.step, &s).second)
      return bad_input(fmt::format("{}: step {} is given twice", path, s.step));
  }
  std::vector<Segment> out;
  std::vector<std::string> missing;
  for (const Step& s : plan.steps) {
    const auto it = by_step.find(s.id);
    if (it == by_step.end())
      missing.push_back(s.id);
    else
      out.push_back(*it->second);
  }
  if (!missing.empty())
    return bad_input(fmt::format("{}: no segment for step{} {} of plan '{}'", path,
                                 missing.size() > 1 ? "s" : "", joined(missing), plan.name));
  return out;
}

}  // namespace gyrocal
