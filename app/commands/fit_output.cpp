#include "app/commands/fit_output.hpp"

#include <iostream>

#include "app/exit/exit_code.hpp"
#include "app/procedure/text_report.hpp"
#include "io/formats/json_text.hpp"
#include "io/session/fit_record.hpp"
#include "io/session/session_store.hpp"

namespace gyrocal {

void add_fit_options(CLI::App* cmd, FitChoice& choice) {
  cmd->add_option("--method", choice.method,
                  "linear: closed form; nlopt: nonlinear refinement of the seed's parameters")
      ->check(CLI::IsMember({"linear", "nlopt"}))
      ->capture_default_str();
  cmd->add_option("--loss", choice.loss, "l2, or huber (robust; needs --method nlopt)")
      ->check(CLI::IsMember({"l2", "huber"}))
      ->capture_default_str();
}

int print_fit(const FitReport& report, const SessionData& session, bool json) {
  if (json)
    std::cout << json_text(fit_to_json(report, session));
  else
    std::cout << format_fit_report(report, session);
  std::cout.flush();
  return exit_code_for(report.verdict);
}

int fail_fit(const Error& e, const SessionData* session, bool json, int exit_code) {
  if (!json) {
    fail(e);
    return exit_code;
  }
  std::cout << json_text(failure_to_json(e, session)) << std::flush;
  std::cerr << "gyrocal: error: " << e.message << "\n";
  return exit_code;
}

int fail_fit(const Error& e, const SessionData* session, bool json) {
  return fail_fit(e, session, json, exit_code_for(e));
}

}  // namespace gyrocal
