// SIGINT, SIGTERM and SIGHUP caught as a flag, so that a long command (the wizard, `record`,
// a capture) ends through its normal path: the terminal restored, what was recorded kept. A
// second signal ends the process at once, as it would uncaught.
#pragma once

namespace gyrocal {

// Installs the handlers (idempotent).
void catch_interrupts();
// The signal that arrived since, 0 if none: a command then exits with 128 + it.
int interrupting_signal();
// 128 + that signal (130 for Ctrl-C), the shell's convention; 0 when none arrived.
int interrupted_exit_code();

}  // namespace gyrocal
