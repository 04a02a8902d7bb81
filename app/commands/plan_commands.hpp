// `gyrocal plan check` and `gyrocal plan suggest`: the plan advisor on the command line.
#pragma once

#include <string>

#include "app/procedure/plan_advice.hpp"

namespace gyrocal {

struct PlanCheckArgs {
  std::string plan = "default";
  NoiseChoice noise;
  bool json = false;
};
int command_plan_check(const PlanCheckArgs& args);

struct PlanSuggestArgs {
  std::string plan = "default";  // whose turntable, checks and tolerances the suggestion keeps
  double budget_min = 0;
  std::string placements = "seed,flipped,static";
  double step_s = 60, setup_s = 60;
  NoiseChoice noise;
};
int command_plan_suggest(const PlanSuggestArgs& args);

}  // namespace gyrocal
