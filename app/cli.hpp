// The gyrocal command line. Exit codes (docs/cli.md): 0 ok; 1 the system failed (I/O, device);
// 2 usage or bad input; 3 a step failed its checks or the fit is not trustworthy.
#pragma once

namespace gyrocal {

enum ExitCode : int { kExitOk = 0, kExitFailure = 1, kExitBadInput = 2, kExitUntrustworthy = 3 };

int run_cli(int argc, char** argv);

}  // namespace gyrocal
