// A live device between steps: read into the placement watch of the step being placed (what
// the screen shows while the operator places the cube, and what `--auto` starts a step on),
// lost when a read fails (unplugged, stalled) until the operator reconnects it.
#pragma once

#include <optional>

#include "app/procedure/placement_monitor.hpp"
#include "app/procedure/procedure.hpp"

namespace gyrocal {

class DeviceWatch {
 public:
  // Reads what the device has into the watch of step `index` (a new watch for a new step).
  // The read's failure, after which the device is lost.
  Status poll(Procedure& procedure, size_t index);
  // The capture reads the source now: the watch starts again after it.
  void release();
  // A failed device: no reads until reconnect().
  void lose();
  bool lost() const { return lost_; }
  // Opens the source again when it was lost.
  Status reconnect(Procedure& procedure);
  // What the watch sees, once it has read something.
  const std::optional<PlacementView>& placement() const { return placement_; }

 private:
  std::optional<PlacementMonitor> monitor_;
  size_t monitor_index_ = 0;
  std::optional<PlacementView> placement_;
  bool lost_ = false;
};

}  // namespace gyrocal
