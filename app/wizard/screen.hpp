// One of the wizard's screens: its keys, its view, and what it does between keys. The wizard
// (wizard.cpp) holds one object per screen and moves between them by the ScreenId each returns;
// help and scrolling are the wizard's own, over every screen.
#pragma once

#include <optional>

#include "app/wizard/wizard_state.hpp"
#include "app/wizard/wizard_view.hpp"

namespace gyrocal {

class Screen {
 public:
  virtual ~Screen() = default;
  // Arriving on the screen, from another one or from itself for the next step.
  virtual void enter(WizardState&) {}
  // Between keys: read a live device, go on capturing. `covered`: the help is drawn over the
  // screen (it goes on capturing, but starts nothing by itself).
  virtual std::optional<ScreenId> tick(WizardState&, bool /*covered*/) { return std::nullopt; }
  // A key the wizard did not take itself; the screen to go to, if not this one.
  virtual std::optional<ScreenId> key(WizardState&, int key) = 0;
  // The view to draw (collected when drawn: a capture's checks are computed at the drawing rate).
  virtual WizardView view(WizardState&) = 0;
  // The screen takes every key itself (a number being typed): no help, no scrolling then.
  virtual bool takes_every_key() const { return false; }
  // How long to wait for a key before the next tick. 0 while capturing: the source is read
  // between keys and the screen drawn at 4 Hz.
  virtual int key_wait_ms(const WizardState&) const { return 250; }
};

}  // namespace gyrocal
