#include "app/wizard/results_screen.hpp"

#include <fmt/format.h>

#include <sstream>

#include "app/exit/exit_code.hpp"
#include "app/procedure/export.hpp"
#include "app/procedure/plan_advice.hpp"
#include "app/procedure/text_report.hpp"

namespace gyrocal {

namespace {

std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

}  // namespace

void ResultsScreen::enter(WizardState& state) {
  exported_.clear();
  confirm_export_ = false;
  auto report = state.procedure.fit();
  fit_error_.reset();
  if (!report) {
    fit_error_ = report.error();
    report_.reset();
    report_lines_.clear();
    state.message = "nothing to fit yet: " + report.error().message;
    return;
  }
  report_ = std::move(*report);
  const SessionData& data = state.procedure.session().data();
  report_lines_ = split_lines(format_fit_report(*report_, data));
  sensor_lines_ = sensor_lines(data);
  completes_ = false;
  // Never on a replay: it has no samples for steps it was not recorded with.
  if (!report_->verdict.precise && !state.procedure.source().traits().recorded) {
    const AdvisorInputs in = advisor_inputs_from(data, state.procedure.source().channels().mag);
    const auto done = completion_of(state.plan(), in.prediction);
    completes_ = done && !done->added.empty();
  }
  state.message.clear();
  // A trustworthy fit goes into the device's history, once (the screen is entered again after
  // a look back at the steps).
  const SessionStore& session = state.procedure.session();
  if (report_->verdict.accepted && state.history_recorded_at != data.updated_at) {
    state.history_recorded_at = data.updated_at;
    state.message =
        record_history(state.history, history_entry(session, *report_, "run", ""), session);
  }
  analyse_static_steps(session);
}

void ResultsScreen::analyse_static_steps(const SessionStore& session) {
  noise_lines_.clear();
  static_noise_ = gyrocal::analyse_static_steps(session);
  if (!static_noise_) {
    noise_lines_.push_back("static steps: " + static_noise_.error().message);
    return;
  }
  if (static_noise_->empty()) return;
  const StaticStepNoise& first = static_noise_->front();
  noise_lines_.push_back("");
  noise_lines_.push_back("static step " + first.step_id +
                         ": overlapping Allan deviation, °/s (x y z)");
  const auto& axes = first.report.axes;
  for (const std::string& line : allan_chart({axes[0].curve, axes[1].curve, axes[2].curve}, 60, 12))
    noise_lines_.push_back("  " + line);
  for (size_t k = 0; k < axes[0].curve.size(); ++k)
    noise_lines_.push_back(fmt::format("  τ {:>9.4g} s  {:.3e}  {:.3e}  {:.3e}",
                                       axes[0].curve[k].tau_s, axes[0].curve[k].adev,
                                       axes[1].curve[k].adev, axes[2].curve[k].adev));
  for (const std::string& line : noise_summary_lines(first.report))
    noise_lines_.push_back("  " + line);
  if (first.accel)
    for (const std::string& line : noise_summary_lines(*first.accel))
      noise_lines_.push_back("  " + line);
}

std::optional<ScreenId> ResultsScreen::key(WizardState& state, int key) {
  if (confirm_export_) {  // the fit is not trustworthy: asked once before writing
    confirm_export_ = false;
    state.message.clear();
    if (key == 'y') export_files(state);
    return std::nullopt;
  }
  if (key == 'e') {
    const std::optional<std::string> question = report_ ? export_question(*report_) : std::nullopt;
    if (question) {
      confirm_export_ = true;
      state.message = *question + "  y: export    any other key: no";
    } else {
      export_files(state);
    }
  }
  if (key == 'r') return redo_suspect(state, 0);
  if (key == 'c' && completes_ && state.complete_plan() == Completion::kAdded) {
    completes_ = false;
    return state.next_step();
  }
  if (key >= '1' && key <= '9') return redo_suspect(state, static_cast<size_t>(key - '1'));
  if (key == 'b') {
    state.index = state.plan().steps.size() - 1;
    state.message.clear();
    return ScreenId::kPlace;
  }
  if (key == 'q') return ScreenId::kQuit;
  return std::nullopt;
}

void ResultsScreen::export_files(WizardState& state) {
  ExportedFiles exported = export_session_files(state.procedure.session(), static_noise_);
  exported_ = std::move(exported.paths);
  if (exported.failure) {
    state.message = "export failed: " + exported.failure->message;
  } else if (report_) {
    state.message = record_history(
        state.history, history_entry(state.procedure.session(), *report_, "export", "wizard"),
        state.procedure.session());
  }
}

std::optional<ScreenId> ResultsScreen::redo_suspect(WizardState& state, size_t n) {
  if (!report_ || n >= report_->suspect_steps.size()) {
    state.message = report_ && !report_->suspect_steps.empty() ? "no such suspect step"
                                                               : "no suspect step to redo";
    return std::nullopt;
  }
  const std::string& id = report_->suspect_steps[n];
  for (size_t i = 0; i < state.plan().steps.size(); ++i)
    if (state.plan().steps[i].id == id) {
      state.index = i;
      state.message = "redo the suspect step " + id;
      state.auto_start = false;
      return ScreenId::kPlace;
    }
  return std::nullopt;
}

WizardView ResultsScreen::view(WizardState& state) {
  return ResultsView{.report = report_ ? &*report_ : nullptr,
                     .report_lines = report_lines_,
                     .noise_lines = noise_lines_,
                     .exported = exported_,
                     .sensor_lines = sensor_lines_,
                     .message = state.message,
                     .can_complete = completes_};
}

std::optional<int> ResultsScreen::exit_code() const {
  if (report_) return exit_code_for(report_->verdict);
  if (fit_error_) return exit_code_for(*fit_error_);
  return std::nullopt;
}

}  // namespace gyrocal
