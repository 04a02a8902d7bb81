#include "app/wizard/place_screen.hpp"

#include "app/wizard/terminal.hpp"

namespace gyrocal {

bool PlaceScreen::starts_by_itself(const WizardState& state) {
  const std::optional<PlacementView>& placement = state.device.placement();
  return state.auto_start && (!state.live() || (placement && placement->ready));
}

std::optional<ScreenId> PlaceScreen::tick(WizardState& state, bool covered) {
  state.watch_placement();
  if (!covered && starts_by_itself(state)) return start_step(state);
  return std::nullopt;
}

int PlaceScreen::key_wait_ms(const WizardState& state) const {
  // A step that starts by itself starts at the next tick, without waiting for a key.
  return starts_by_itself(state) ? 0 : state.between_steps_wait_ms();
}

std::optional<ScreenId> PlaceScreen::key(WizardState& state, int key) {
  if (key == Terminal::kEnter) return start_step(state);
  if (key == 's') {
    state.skipped.insert(state.index);
    state.message =
        "skipped " + state.plan().steps.at(state.index).id + " (it stays to be captured)";
    return state.next_step();
  }
  if (key == 'b' && state.index > 0) {
    --state.index;
    state.message.clear();
  }
  if (key == 'q') return ScreenId::kQuit;
  return std::nullopt;
}

WizardView PlaceScreen::view(WizardState& state) {
  StepView v = state.step_view();
  v.placement = state.device.placement();
  return v;
}

std::optional<ScreenId> PlaceScreen::start_step(WizardState& state) {
  const Step& step = state.plan().steps.at(state.index);
  state.device.release();  // the capture reads the source now
  Status reconnected = state.device.reconnect(state.procedure);
  if (!reconnected) {
    state.message = "reconnecting failed; press Enter to try again\n" + reconnected.error().message;
    return std::nullopt;
  }
  if (state.procedure.session().data().steps.at(state.index).status == StepStatus::kDone) {
    Status redo = state.procedure.redo(step.id);  // captured again; the old one kept until then
    if (!redo) {
      state.message = redo.error().message;
      return std::nullopt;
    }
  }
  auto capture = state.procedure.begin_capture(state.index);
  if (!capture) {
    state.message = "cannot start " + step.id + ": " + capture.error().message;
    state.auto_start = false;  // do not retry in a loop: the operator decides
    return std::nullopt;
  }
  state.capture.emplace(std::move(*capture));
  state.progress = state.capture->progress(false);
  state.message.clear();
  return ScreenId::kCapture;
}

}  // namespace gyrocal
