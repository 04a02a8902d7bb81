// `gyrocal noise`: the Allan deviation and the noise terms of a still record (docs/noise.md),
// printed as text or JSON, optionally also as a Kalibr imu.yaml and an SVG plot.
#pragma once

#include <CLI/CLI.hpp>

namespace gyrocal {

// The `noise` subcommand; its exit code lands in `exit_code` when it is the one given.
void add_noise_command(CLI::App& app, int& exit_code);

}  // namespace gyrocal
