#include "app/wizard/failed_screen.hpp"

#include "core/base/invariant.hpp"

namespace gyrocal {

void FailedScreen::enter(WizardState& state) {
  GYROCAL_INVARIANT(state.capture);  // the capture screen comes here with the step it ended
  auto record = state.capture->result();
  problems_ = record ? record->checks->problems() : std::vector<std::string>{};
  confirm_keep_ = false;
}

std::optional<ScreenId> FailedScreen::key(WizardState& state, int key) {
  if (confirm_keep_) {
    if (key == 'y') return state.commit(true);
    if (key == 'n') confirm_keep_ = false;
    return std::nullopt;
  }
  if (key == 'r') {
    state.abort_capture();
    state.message = "redo " + state.plan().steps.at(state.index).id + ": place the cube again";
    state.auto_start = false;
    return ScreenId::kPlace;
  }
  if (key == 'k') confirm_keep_ = true;
  if (key == 'q') {
    state.abort_capture();
    return ScreenId::kQuit;
  }
  return std::nullopt;
}

WizardView FailedScreen::view(WizardState& state) {
  StepView v = state.step_view();
  v.capturing = true;
  v.problems = problems_;
  v.confirm_keep = confirm_keep_;
  return v;
}

}  // namespace gyrocal
