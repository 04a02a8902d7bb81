// `gyrocal report`: a fitted session's calibration report written as one HTML file
// (app/report/report.hpp composes it; docs/report.md).
#pragma once

#include <CLI/CLI.hpp>

namespace gyrocal {

// The `report` subcommand; its exit code lands in `exit_code` when it is the one given.
void add_report_command(CLI::App& app, int& exit_code);

}  // namespace gyrocal
