// One step of a plan captured from a source to its end, with no session: what the source tests
// check a live device's outcome with (a record, or the error that stopped it).
#pragma once

#include "app/procedure/step_capture.hpp"

namespace gyrocal::testing {

inline Result<StepRecord> capture_step_to_end(Source& source, const Plan& plan, size_t index = 0) {
  auto capture = StepCapture::begin(plan, index, source, std::nullopt, "");
  if (!capture) return capture.error();
  return capture_to_end(*capture, {});
}

}  // namespace gyrocal::testing
