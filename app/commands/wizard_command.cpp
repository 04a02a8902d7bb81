#include "app/commands/wizard_command.hpp"

#include <unistd.h>

#include <cstring>
#include <iostream>
#include <memory>

#include "app/commands/history_command.hpp"
#include "app/commands/run_command.hpp"
#include "app/exit/exit_code.hpp"
#include "app/exit/interrupt.hpp"
#include "app/wizard/terminal.hpp"
#include "app/wizard/wizard.hpp"
#include "io/sources/source.hpp"

namespace gyrocal {

namespace {

int command_wizard(const WizardOptions& options) {
  if (!::isatty(STDIN_FILENO) || !::isatty(STDOUT_FILENO)) {
    std::cerr << "gyrocal: wizard: standard input or output is not a terminal: running the plan "
                 "as `gyrocal run` does\n";
    RunArgs run;
    run.procedure = options.procedure;
    run.rpm = options.procedure.operator_rpm;
    run.history = options.history;
    return command_run(run);
  }
  auto terminal = open_ncurses_terminal();
  if (!terminal) return fail(terminal.error());
  auto code = run_wizard(options, **terminal);
  terminal->reset();  // the terminal restored before anything is printed
  if (!code) return fail(code.error());
  if (const int interrupted = interrupted_exit_code()) {
    std::cerr << "gyrocal: wizard interrupted (" << strsignal(interrupting_signal())
              << "); the session is saved: gyrocal wizard --session "
              << options.procedure.session_dir << " resumes\n";
    return interrupted;
  }
  return *code;
}

}  // namespace

void add_wizard_command(CLI::App& app, int& exit_code) {
  auto wizard = std::make_shared<WizardOptions>();
  auto* cmd = app.add_subcommand("wizard",
                                 "the operator's guided procedure on a terminal (docs/wizard.md)");
  cmd->add_option("--source", wizard->procedure.source,
                  source_usage() + "; default: the simulated bench, paced in real time");
  cmd->add_option("--plan", wizard->procedure.plan,
                  "plan file, or a built-in plan: default or seed");
  cmd->add_option("--session", wizard->procedure.session_dir,
                  "session directory (created, or resumed)")
      ->capture_default_str();
  cmd->add_option("--rpm", wizard->procedure.operator_rpm,
                  "a tachometer reading, used without a magnetometer");
  add_history_options(cmd, wizard->history);
  cmd->add_flag("--auto", wizard->auto_start,
                "start each step by itself: on sim and replay as soon as the previous one "
                "is stored, on a live device when the cube is placed and the platter "
                "settled");
  cmd->add_flag("--fast", wizard->fast,
                "the simulated bench twenty times faster than real time (demos, tests)");
  cmd->callback([wizard, &exit_code] { exit_code = command_wizard(*wizard); });
}

}  // namespace gyrocal
