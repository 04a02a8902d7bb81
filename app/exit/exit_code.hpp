// How a command ends. Exit codes (docs/cli.md): 0 ok; 1 the system failed (I/O, device);
// 2 usage or bad input; 3 a step failed its checks or the fit is not trustworthy; 128 + N when
// signal N interrupted it (interrupt.hpp).
#pragma once

namespace gyrocal {

enum ExitCode : int { kExitOk = 0, kExitFailure = 1, kExitBadInput = 2, kExitUntrustworthy = 3 };

struct Error;
struct Verdict;
// The exit code an error means (docs/cli.md): 2 for bad input or an unidentifiable plan, 1 for
// the system (I/O, a device), 3 for steps that failed their checks with nothing left to fit.
int exit_code_for(const Error& e);
// The exit code a fit's verdict means: 0 accepted, 3 not. Every command that fits uses these
// two, so `run`, `fit`, `export` and the wizard end alike.
int exit_code_for(const Verdict& v);
// Prints "gyrocal: error: …" on standard error, after whatever standard output holds, and
// returns the error's exit code: how every command ends on an error. With `json` (the command
// was given --json) standard output also gets the one document a script reads:
// {"error": {"code", "message"}} (docs/json.md).
int fail(const Error& e, bool json = false);
// Whether the command line asks for JSON: a "--json" argument before any "--". Read before
// the arguments are parsed, so that a usage error, too, answers in JSON.
bool json_requested(int argc, char** argv);

}  // namespace gyrocal
