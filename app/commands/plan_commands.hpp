// `gyrocal plan show` (a plan as the TOML file to edit), `plan check` and `plan suggest`: the
// plan advisor on the command line (docs/plan.md).
#pragma once

#include <CLI/CLI.hpp>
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

// The `plan` subcommand and its three; the exit code of the one given lands in `exit_code`.
void add_plan_commands(CLI::App& app, int& exit_code);

}  // namespace gyrocal
