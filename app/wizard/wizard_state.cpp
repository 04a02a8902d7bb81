#include "app/wizard/wizard_state.hpp"

#include "core/base/invariant.hpp"
#include "core/base/text.hpp"

namespace gyrocal {

StepView WizardState::step_view() const {
  StepView v;
  v.plan = &plan();
  v.index = index;
  v.progress = progress;
  v.note = message;
  v.auto_start = auto_start;
  return v;
}

ScreenId WizardState::next_step() {
  for (size_t i : procedure.steps_to_capture())
    if (!skipped.count(i)) {
      index = i;
      return ScreenId::kPlace;
    }
  return ScreenId::kResults;
}

void WizardState::watch_placement() {
  if (!live()) return;
  Status polled = device.poll(procedure, index);
  if (!polled) lose_source(polled.error());
}

void WizardState::lose_source(const Error& e) {
  device.lose();
  auto_start = false;
  message = "the device stopped; press Enter to reconnect\n" + e.message;
}

void WizardState::abort_capture() {
  if (capture) capture->abort();
  capture.reset();
}

ScreenId WizardState::commit(bool keep_failed) {
  GYROCAL_INVARIANT(capture);
  auto stored = procedure.commit(index, *capture, keep_failed);
  capture.reset();
  if (!stored) {
    message = "could not store the step: " + stored.error().message;
    auto_start = false;
    return ScreenId::kPlace;
  }
  skipped.erase(index);
  message = "step " + stored->id + " stored" + (keep_failed ? ", with its warning" : "");
  return next_step();
}

Completion WizardState::complete_plan() {
  auto extension = procedure.complete_plan();
  if (!extension) {
    message = "could not complete the plan: " + extension.error().message;
    return Completion::kFailed;
  }
  if (extension->step_ids.empty()) {
    message = "the plan reaches every tolerance it can: nothing added";
    return Completion::kNothingAdded;
  }
  message =
      "added to this session's plan: " + joined(extension->step_ids) + " (" + extension->why + ")";
  return Completion::kAdded;
}

}  // namespace gyrocal
