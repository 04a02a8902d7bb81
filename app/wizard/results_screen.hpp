// The fit of the steps captured: the verdict and what to do about it first, the report, the
// accelerometer's and magnetometer's lines, a long static step's Allan deviation. `e` exports
// (asking first for a fit that is not trustworthy), `1`–`9` and `r` redo a suspect step, `c`
// captures the steps the fit's precision calls for, `b` goes back to the last step.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "app/procedure/noise_analysis.hpp"
#include "app/wizard/screen.hpp"
#include "core/fit/fit.hpp"

namespace gyrocal {

class ResultsScreen : public Screen {
 public:
  // Fits the session as it stands.
  void enter(WizardState& state) override;
  std::optional<ScreenId> key(WizardState& state, int key) override;
  WizardView view(WizardState& state) override;
  // The wizard's exit code once the results have been shown: run's, by the verdict or by why
  // nothing was fitted; none before.
  std::optional<int> exit_code() const;

 private:
  // The static steps long enough for an Allan curve: the first one's deviation at octave taus
  // and noise terms for the screen, all of them for the export.
  void analyse_static_steps(const SessionStore& session);
  void export_files(WizardState& state);
  // The suspect step `n` (0: the first), to capture again.
  std::optional<ScreenId> redo_suspect(WizardState& state, size_t n);

  std::optional<FitReport> report_;
  std::optional<Error> fit_error_;  // why nothing was fitted, when nothing was
  std::vector<std::string> report_lines_;
  std::vector<std::string> sensor_lines_;  // the accelerometer's and magnetometer's verdicts
  std::vector<std::string> noise_lines_;
  Result<std::vector<StaticStepNoise>> static_noise_ = std::vector<StaticStepNoise>{};
  std::vector<std::string> exported_;
  bool completes_ = false;       // the fit is beyond a tolerance the advisor's steps reach
  bool confirm_export_ = false;  // `e` on a fit that is not trustworthy asked first
};

}  // namespace gyrocal
