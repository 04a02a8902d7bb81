#include "app/wizard/capture_screen.hpp"

#include "core/base/invariant.hpp"

namespace gyrocal {

std::optional<ScreenId> CaptureScreen::tick(WizardState& state, bool /*covered*/) {
  GYROCAL_INVARIANT(state.capture);  // the place screen starts it before coming here
  auto ended = state.capture->poll();
  if (!ended) {
    const std::string what =
        "the capture stopped, nothing of it stored: " + state.capture->fail(ended.error()).message;
    state.capture.reset();
    if (state.live())
      state.lose_source(Error{ended.error().code, what});
    else
      state.message = what;
    state.auto_start = false;
    return ScreenId::kPlace;
  }
  if (!*ended) return std::nullopt;
  state.progress = state.capture->progress(true);
  auto record = state.capture->result();
  if (!record) {
    state.message = record.error().message;
    state.auto_start = false;
    state.abort_capture();
    return ScreenId::kPlace;
  }
  if (record->status == StepStatus::kFailed) return ScreenId::kFailed;
  return state.commit(false);
}

std::optional<ScreenId> CaptureScreen::key(WizardState& state, int key) {
  if (key == 'a') {
    state.abort_capture();
    state.message = "aborted: nothing of that capture was kept";
    state.auto_start = false;
    return ScreenId::kPlace;
  }
  if (key == 'q') {
    state.abort_capture();
    return ScreenId::kQuit;
  }
  return std::nullopt;
}

WizardView CaptureScreen::view(WizardState& state) {
  GYROCAL_INVARIANT(state.capture);
  state.progress = state.capture->progress(true);
  StepView v = state.step_view();
  v.capturing = true;
  return v;
}

}  // namespace gyrocal
