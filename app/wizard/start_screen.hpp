// The first screen: the source, the plan with what the plan advisor predicts of it, the
// session, the turntable; `t` types a tachometer reading, `c` completes the plan, `p` switches
// a new session between the default plan and the seed's.
#pragma once

#include <string>
#include <vector>

#include "app/wizard/screen.hpp"

namespace gyrocal {

class StartScreen : public Screen {
 public:
  explicit StartScreen(const Procedure& procedure);
  std::optional<ScreenId> tick(WizardState& state, bool covered) override;
  std::optional<ScreenId> key(WizardState& state, int key) override;
  WizardView view(WizardState& state) override;
  bool takes_every_key() const override { return typing_active_; }
  int key_wait_ms(const WizardState& state) const override { return state.between_steps_wait_ms(); }

 private:
  // What the start screen says: what resuming found (a changed step to capture again), the
  // plan's predicted standard errors, then what it cannot reach and the step that would.
  struct Advice {
    std::vector<std::string> lines;
    bool completes = false;  // the advisor has steps that complete the plan
  };
  static Advice advice_for(const Procedure& procedure);

  // Whether the plan advisor has steps to add; never on a replay (it has no samples for steps
  // it was not recorded with).
  bool can_complete(const WizardState& state) const;
  // The built-in plan a session with nothing captured may switch to: the seed's nine steps for
  // the default plan and back (docs/plan.md); none for a plan file or once a step is done.
  static std::string other_plan(const WizardState& state);
  void switch_plan(WizardState& state);
  void complete_plan(WizardState& state);
  void type_rpm(WizardState& state, int key);

  Advice advice_;
  std::string typing_;  // the tachometer reading being typed
  bool typing_active_ = false;
};

}  // namespace gyrocal
