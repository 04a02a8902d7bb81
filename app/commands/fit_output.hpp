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

// How `run` and `fit` end on an error: the message on standard error and, with `json`, one
// document on standard output: the failure as the fit's JSON (the session's steps when there is
// a session). Returns `exit_code`, by default the error's own.
int fail_fit(const Error& e, const SessionData* session, bool json, int exit_code);
int fail_fit(const Error& e, const SessionData* session, bool json);

}  // namespace gyrocal
