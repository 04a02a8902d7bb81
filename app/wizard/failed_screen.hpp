// A step ended with a failed check: what was seen. `r` redoes the step; `k`, then `y` to
// confirm, keeps it with its problems recorded in the step's notes (it is then fitted).
#pragma once

#include <string>
#include <vector>

#include "app/wizard/screen.hpp"

namespace gyrocal {

class FailedScreen : public Screen {
 public:
  void enter(WizardState& state) override;
  std::optional<ScreenId> key(WizardState& state, int key) override;
  WizardView view(WizardState& state) override;

 private:
  std::vector<std::string> problems_;
  bool confirm_keep_ = false;  // `k` was pressed: y keeps the step, n does not
};

}  // namespace gyrocal
