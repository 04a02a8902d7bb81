#include "app/cli/cli.hpp"

#include <CLI/CLI.hpp>
#include <iostream>
#include <new>
#include <sstream>
#include <string>

#include "app/commands/capture_commands.hpp"
#include "app/commands/device_commands.hpp"
#include "app/commands/fit_commands.hpp"
#include "app/commands/history_command.hpp"
#include "app/commands/noise_command.hpp"
#include "app/commands/plan_commands.hpp"
#include "app/commands/report_command.hpp"
#include "app/commands/run_command.hpp"
#include "app/commands/wizard_command.hpp"
#include "app/exit/exit_code.hpp"
#include "core/base/result.hpp"
#include "io/formats/json_text.hpp"

namespace gyrocal {

namespace {

// A usage error, --help or --version. With --json the text goes to standard error and the
// document to standard output: {"help": text}, or an error document for a usage error.
int parse_error(const CLI::App& app, const CLI::ParseError& e, bool json) {
  if (!json) {
    const int code = app.exit(e);
    return code == 0 ? kExitOk : kExitBadInput;
  }
  std::ostringstream text;
  const int code = app.exit(e, text, text);
  std::cerr << text.str();
  if (code == 0) {
    std::cout << json_text({{"help", text.str()}});
    return kExitOk;
  }
  std::cout << json_text(error_to_json(bad_input(e.what())));
  return kExitBadInput;
}

int run_commands(int argc, char** argv) {
  CLI::App app{"gyrocal: calibrate an IMU (gyroscope, accelerometer, magnetometer) on a turntable"};
  app.set_version_flag("--version", std::string("gyrocal ") + GYROCAL_VERSION);
  app.require_subcommand(1);
  // The command given sets it from its callback, once the whole line is parsed.
  int exit_code = kExitBadInput;
  add_run_command(app, exit_code);
  add_fit_command(app, exit_code);
  add_export_command(app, exit_code);
  add_history_command(app, exit_code);
  add_noise_command(app, exit_code);
  add_report_command(app, exit_code);
  add_wizard_command(app, exit_code);
  add_plan_commands(app, exit_code);
  add_record_command(app, exit_code);
  add_capture_command(app, exit_code);
  add_devices_command(app, exit_code);
  add_hid_commands(app, exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return parse_error(app, e, json_requested(argc, argv));
  }
  return exit_code;
}

}  // namespace

// The edge: nothing that escapes a command may end the process with an uncaught exception.
int run_cli(int argc, char** argv) {
  const bool json = json_requested(argc, argv);
  try {
    return run_commands(argc, argv);
  } catch (const std::bad_alloc&) {
    return fail(io_error("out of memory"), json);
  } catch (const std::exception& e) {
    return fail(io_error(e.what()), json);
  }
}

}  // namespace gyrocal
