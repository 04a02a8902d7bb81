// A step being captured: the source read between keys, the live checks and the spectrum drawn
// four times a second. The step ends stored (the next step), with a failed check (the failed
// screen), or lost with the device; `a` aborts it.
#pragma once

#include "app/wizard/screen.hpp"

namespace gyrocal {

class CaptureScreen : public Screen {
 public:
  std::optional<ScreenId> tick(WizardState& state, bool covered) override;
  std::optional<ScreenId> key(WizardState& state, int key) override;
  WizardView view(WizardState& state) override;
  int key_wait_ms(const WizardState&) const override { return 0; }
};

}  // namespace gyrocal
