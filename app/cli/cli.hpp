// The gyrocal command line: every command added by its own file in app/commands/, parsed, and
// the one given run. Exit codes: app/exit/exit_code.hpp, docs/cli.md.
#pragma once

namespace gyrocal {

// The whole program: main() only calls this. Nothing escapes it as an exception; --json gets
// one document on standard output on every path.
int run_cli(int argc, char** argv);

}  // namespace gyrocal
