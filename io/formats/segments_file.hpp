// A segments file: where each of a plan's steps is in one recording of the whole bench, set by
// hand when the steps found in it are not what the bench did (run --segments FILE,
// docs/logs.md). A CSV with the header `step,start_s,end_s`, one row per step, the times in
// seconds from the recording's first sample (as the table of what was found prints them);
// blank lines and lines starting with '#' are skipped.
#pragma once

#include <string>
#include <vector>

#include "core/base/result.hpp"
#include "core/model/plan.hpp"

namespace gyrocal {

struct Segment {
  std::string step;
  double start_s = 0, end_s = 0;
};

Result<std::vector<Segment>> parse_segments(const std::string& text, const std::string& path);
Result<std::vector<Segment>> read_segments_file(const std::string& path);

// Each of the plan's steps' segment, in the plan's order; an error naming a step of the plan
// that has none, a row naming a step not in it, or a step given twice.
Result<std::vector<Segment>> segments_for_plan(const std::vector<Segment>& segments,
                                               const Plan& plan, const std::string& path);

}  // namespace gyrocal
