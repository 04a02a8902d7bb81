// `gyrocal wizard`: the operator's guided procedure on a terminal (app/wizard/, docs/wizard.md);
// without a terminal it runs the plan as `gyrocal run` does.
#pragma once

#include <CLI/CLI.hpp>

namespace gyrocal {

// The `wizard` subcommand; its exit code lands in `exit_code` when it is the one given.
void add_wizard_command(CLI::App& app, int& exit_code);

}  // namespace gyrocal
