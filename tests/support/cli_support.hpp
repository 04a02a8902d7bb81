// The tests that run the real binary: `gyrocal(args)` runs it (GYROCAL_BINARY, defined by
// tests/CMakeLists.txt for these tests) and captures its output and exit code.
#pragma once

#include <string>

#include "tests/support/test_support.hpp"

namespace gyrocal::testing {

inline CommandResult gyrocal(const std::string& args) {
  return run_command(std::string(GYROCAL_BINARY) + " " + args);
}

}  // namespace gyrocal::testing
