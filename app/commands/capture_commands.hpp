// Captures outside a whole run: `record` writes what any source delivers as a replay CSV file
// (a capture made on one machine, fitted on another), `capture` takes one step of a session and
// exits (a production fixture that moves the IMU itself). docs/cli.md.
#pragma once

#include <optional>
#include <string>

#include "app/procedure/procedure.hpp"

namespace gyrocal {

struct RecordArgs {
  std::string source = "sim";
  double duration_s = 0;
  std::string output;
  std::string plan = "default";  // sim and replay deliver a step: which one
  std::string step;              // default: the plan's first
};
int command_record(const RecordArgs& args);

struct CaptureArgs {
  ProcedureOptions procedure;
  std::string step;
  bool json = false;
};
int command_capture(const CaptureArgs& args);

}  // namespace gyrocal
