// One recording of the whole simulated bench, as `record` without --step writes it: every step
// of the plan in order, with the simulated handling between them (SimSource::begin_handling).
#pragma once

#include <string>
#include <vector>

#include "core/base/sample.hpp"
#include "core/model/plan.hpp"
#include "io/sources/source.hpp"

namespace gyrocal::testing {

inline std::vector<Sample> whole_session(Source& source, const Plan& plan) {
  std::vector<Sample> out, buffer(4096);
  auto read_all = [&] {
    for (;;) {
      auto got = source.read(buffer, std::chrono::milliseconds(0));
      if (!got || got->step_ended) return;
      out.insert(out.end(), buffer.begin(), buffer.begin() + static_cast<long>(got->samples));
    }
  };
  for (size_t i = 0; i < plan.steps.size(); ++i) {
    if (i > 0 && source.begin_handling(plan, plan.steps[i])) read_all();
    if (!source.begin_step(plan, plan.steps[i])) return {};
    read_all();
  }
  return out;
}

}  // namespace gyrocal::testing
