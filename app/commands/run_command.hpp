// `gyrocal run`: every step of the plan captured (resuming a session), then the fit. What a
// script or a production fixture calls; the wizard without a terminal falls back to it.
#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <string>
#include <vector>

#include "app/commands/fit_output.hpp"
#include "app/procedure/history_record.hpp"
#include "app/procedure/procedure.hpp"

namespace gyrocal {

struct RunArgs {
  ProcedureOptions procedure;
  std::vector<std::string> redo;
  std::optional<double> rpm;
  bool json = false;
  bool auto_start = false;  // a live device: start each step when the cube is placed
  // Complete the plan with the advisor's steps before capturing, and again once after a fit
  // that is beyond a tolerance (with the noise and placement then measured).
  bool complete = false;
  // A log source's steps set by hand (io/formats/segments_file.hpp): the spec's segments=.
  std::string segments;
  FitChoice fit;
  HistoryOptions history;  // where a trustworthy fit is recorded
};
int command_run(const RunArgs& args);

// The `run` subcommand; its exit code lands in `exit_code` when it is the one given.
void add_run_command(CLI::App& app, int& exit_code);

}  // namespace gyrocal
