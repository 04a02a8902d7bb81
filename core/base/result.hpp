// Errors as values: a Result<T> holds either a T or an Error. Library code returns these;
// only the app turns them into messages and exit codes.
#pragma once

#include <string>
#include <utility>
#include <variant>

namespace gyrocal {

enum class ErrorCode {
  kBadInput,      // a file, plan, option or data that cannot be used as given (exit 2)
  kUnidentified,  // the plan cannot determine all parameters (exit 2)
  kIo,            // the operating system refused a read or write (exit 1)
  kDevice,        // a source failed while capturing (exit 1)
  kSolver,        // the optimiser failed on inputs it was given as valid (exit 1)
  kInterrupted,   // a signal (Ctrl-C, SIGTERM, SIGHUP) stopped the command (exit 128 + signal)
  kChecksFailed,  // steps failed their live checks, and without them nothing can be fitted (exit 3)
};

// The error's name in JSON and messages: bad_input, unidentified, io, device, solver,
// interrupted, checks_failed.
inline const char* to_string(ErrorCode code) {
  switch (code) {
    case ErrorCode::kBadInput:
      return "bad_input";
    case ErrorCode::kUnidentified:
      return "unidentified";
    case ErrorCode::kIo:
      return "io";
    case ErrorCode::kDevice:
      return "device";
    case ErrorCode::kSolver:
      return "solver";
    case ErrorCode::kInterrupted:
      return "interrupted";
    case ErrorCode::kChecksFailed:
      return "checks_failed";
  }
  return "unknown";
}

struct Error {
  ErrorCode code = ErrorCode::kBadInput;
  std::string message;
};

inline Error bad_input(std::string message) {
  return {ErrorCode::kBadInput, std::move(message)};
}
inline Error io_error(std::string message) {
  return {ErrorCode::kIo, std::move(message)};
}

template <class T>
class [[nodiscard]] Result {
 public:
  Result(T value) : v_(std::move(value)) {}      // NOLINT(google-explicit-constructor)
  Result(Error error) : v_(std::move(error)) {}  // NOLINT(google-explicit-constructor)

  bool ok() const { return v_.index() == 0; }
  explicit operator bool() const { return ok(); }
  T& value() & { return std::get<0>(v_); }
  const T& value() const& { return std::get<0>(v_); }
  T&& value() && { return std::get<0>(std::move(v_)); }
  T& operator*() & { return value(); }
  const T& operator*() const& { return value(); }
  T* operator->() { return &value(); }
  const T* operator->() const { return &value(); }
  const Error& error() const { return std::get<1>(v_); }

 private:
  std::variant<T, Error> v_;
};

// Result<void>: success or an Error.
struct Ok {};
using Status = Result<Ok>;
inline Status ok_status() {
  return Ok{};
}

}  // namespace gyrocal

// A Status whose failure the caller passes on as it is: GYROCAL_TRY(write_all(fd, text));
// returns its Error from the enclosing function (of any Result type). A Result whose value is
// used goes by name: `auto x = f(); if (!x) return x.error();`.
#define GYROCAL_TRY(expr)                                      \
  do {                                                         \
    if (::gyrocal::Status s_ = (expr); !s_) return s_.error(); \
  } while (0)
