// A step waiting for its placement: what to do in words and a drawing of the cube on its
// wedge, what a live device sees meanwhile. Enter starts the capture (by itself with --auto,
// once a live device sees the cube placed); `s` skips the step, `b` goes back one.
#pragma once

#include "app/wizard/screen.hpp"

namespace gyrocal {

class PlaceScreen : public Screen {
 public:
  std::optional<ScreenId> tick(WizardState& state, bool covered) override;
  std::optional<ScreenId> key(WizardState& state, int key) override;
  WizardView view(WizardState& state) override;
  int key_wait_ms(const WizardState& state) const override;

 private:
  // The simulator and a replay place the cube themselves; a device starts when it is placed.
  static bool starts_by_itself(const WizardState& state);
  // The capture of the step in hand (kCapture), after reconnecting a lost device and keeping
  // a step captured before until the new capture is committed; here again when it cannot start.
  static std::optional<ScreenId> start_step(WizardState& state);
};

}  // namespace gyrocal
