// What `run` and `fit` share: the fit's options on the command line, and how the fit (or its
// failure) is printed: the text report, or with --json one document (docs/json.md).
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "core/fit/fit.hpp"

namespace gyrocal {

struct Error;
struct SessionData;

struct FitChoice {
  std::string method = "linear";
  std::string loss = "l2";
  FitMethod fit_method() const {
    return method == "nlopt" ? FitMethod::kNlopt : FitMethod::kLinear;
  }
  FitLoss fit_loss() const { return loss == "huber" ? FitLoss::kHuber : FitLoss::kL2; }
};

// --method and --loss.
void add_fit_options(CLI::App* cmd, FitChoice& choice);

// The fit as text or JSON on standard output; exit 0 if trustworthy, 3 if not.
int print_fit(const FitReport& report, const SessionData& session, bool json);

// With --json a script gets one document on standard output whatever happens: the failure
// as JSON (the session's steps when there is a session), the message on standard error.
int fail_json(const Error& e, const SessionData* session, int exit_code);

}  // namespace gyrocal
