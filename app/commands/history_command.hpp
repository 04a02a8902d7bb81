// `gyrocal history [DEVICE]`: the devices a calibration history holds, or one device's
// calibrations and each parameter's change since the one before (docs/history.md); and the
// --history, --no-history and --device options `run` and `export` share.
#pragma once

#include <CLI/CLI.hpp>

#include "app/procedure/history_record.hpp"

namespace gyrocal {

void add_history_options(CLI::App* cmd, HistoryOptions& options);

void add_history_command(CLI::App& app, int& exit_code);

}  // namespace gyrocal
