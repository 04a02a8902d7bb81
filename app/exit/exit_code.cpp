#include "app/exit/exit_code.hpp"

#include <cstdio>
#include <iostream>
#include <string_view>

#include "app/exit/interrupt.hpp"
#include "core/base/result.hpp"
#include "core/fit/fit.hpp"
#include "io/formats/json_text.hpp"

namespace gyrocal {

int exit_code_for(const Error& e) {
  switch (e.code) {
    case ErrorCode::kBadInput:
    case ErrorCode::kUnidentified:
      return kExitBadInput;
    case ErrorCode::kIo:
    case ErrorCode::kDevice:
    case ErrorCode::kSolver:
      return kExitFailure;
    case ErrorCode::kChecksFailed:
      return kExitUntrustworthy;
    case ErrorCode::kInterrupted: {
      const int code = interrupted_exit_code();
      return code ? code : kExitFailure;
    }
  }
  return kExitFailure;
}

int exit_code_for(const Verdict& v) {
  return v.accepted ? kExitOk : kExitUntrustworthy;
}

int fail(const Error& e, bool json) {
  if (json) std::cout << json_text(error_to_json(e));
  std::fflush(stdout);
  std::cout.flush();
  std::cerr << "gyrocal: error: " << e.message << "\n";
  return exit_code_for(e);
}

bool json_requested(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg == "--") return false;
    if (arg == "--json") return true;
  }
  return false;
}

}  // namespace gyrocal
