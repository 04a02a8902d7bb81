// Captures outside a whole run: `record` writes what any source delivers as a replay CSV file
// (a capture made on one machine, fitted on another), `capture` takes one step of a session and
// exits (a production fixture that moves the IMU itself). docs/cli.md.
#pragma once

#include <CLI/CLI.hpp>
#include <optional>
#include <string>

#include "app/procedure/procedure.hpp"

namespace gyrocal {

struct RecordArgs {
  std::string source = "sim";
  double duration_s = 0;
  std::string output;
  std::string plan = "default";  // sim and replay deliver the plan's steps
  std::string step;              // one of them; default: all, one after another
  std::string format;            // "csv" or "mcap"; default: by the output's extension
};
int command_record(const RecordArgs& args);

struct CaptureArgs {
  ProcedureOptions procedure;
  std::string step;
  bool json = false;
  bool complete = false;  // add the plan advisor's steps to the session's plan first
};
int command_capture(const CaptureArgs& args);

// The `record` and `capture` subcommands; the exit code of the one given lands in `exit_code`.
void add_record_command(CLI::App& app, int& exit_code);
void add_capture_command(CLI::App& app, int& exit_code);

}  // namespace gyrocal
