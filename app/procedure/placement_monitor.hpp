// Reads a live source between steps into a PlacementWatch for the step to come: what the
// wizard shows while the operator places the cube, and what `--auto` starts a step on.
#pragma once

#include <chrono>
#include <vector>

#include "core/checks/placement_watch.hpp"
#include "io/sources/source.hpp"

namespace gyrocal {

class PlacementMonitor {
 public:
  PlacementMonitor(Source& source, const Plan& plan, const Step& step)
      : source_(&source), watch_(plan, step, source.channels().accel) {}
  // Reads what the source has, waiting at most `timeout` for the first of it: as many reads as
  // it takes to empty what has arrived (a 32 kHz device fills many buffers between two screen
  // refreshes), at most 64 of them.
  Status poll(std::chrono::milliseconds timeout) {
    for (int reads = 0; reads < 64; ++reads) {
      auto got = source_->read(buffer_, reads == 0 ? timeout : std::chrono::milliseconds(0));
      if (!got) return got.error();
      for (size_t i = 0; i < got->samples; ++i) watch_.add(buffer_[i]);
      if (got->samples < buffer_.size() || got->step_ended) break;
    }
    return ok_status();
  }
  PlacementView view() const { return watch_.view(); }

 private:
  Source* source_;
  PlacementWatch watch_;
  std::vector<Sample> buffer_ = std::vector<Sample>(1024);
};

}  // namespace gyrocal
