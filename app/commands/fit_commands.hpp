// `gyrocal fit` (a session's captured steps fitted again, with another method or after an
// edit) and `gyrocal export` (the stored fit as parameters JSON or a C header).
#pragma once

#include <CLI/CLI.hpp>

namespace gyrocal {

// The `fit` and `export` subcommands; the exit code of the one given lands in `exit_code`.
void add_fit_command(CLI::App& app, int& exit_code);
void add_export_command(CLI::App& app, int& exit_code);

}  // namespace gyrocal
