// The plan's steps found in one recording of the whole bench (docs/logs.md): the still and
// turning stretches (stretches.hpp) matched to the steps in the plan's order and by which face
// is up — a turning stretch by the rate's direction in the sensor frame, the gyro's bias out
// (its scale and cross-axis errors tilt it by 2–3° at most), a still one by gravity as the
// accelerometer reads it — within the live pose check's limit (pose_fail_deg). A still stretch
// that no static step takes is a pause (the cube resting, the operator fetching a wedge); a
// turning one that no step takes, a step not found, one found out of order and one too short
// are what the recording does not match, each said with its times.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/base/sample.hpp"
#include "core/model/plan.hpp"

namespace gyrocal {

struct FoundStep {
  size_t first = 0, end = 0;      // the step's samples in the recording, [first, end)
  double start_s = 0, end_s = 0;  // seconds from the recording's first sample
  double still_s = 0;             // its still part (a rotating step's static window)
  double turning_s = 0;           // its steady turning (0 for a static step)
  std::string pose;               // the pose as measured: "z up, tilted 29.6° toward +x"
};

struct StepFinding {
  std::vector<std::optional<FoundStep>> steps;  // one per plan step
  // What does not match the plan; empty when every step was found, in order, long enough.
  std::vector<std::string> problems;
  // What was found, a line per stretch in time order (start, end, kind, pose, what it is).
  std::vector<std::string> table;
  bool matches() const { return problems.empty(); }
};

StepFinding find_plan_steps(std::span<const Sample> samples, const Plan& plan,
                            const Channels& channels);

}  // namespace gyrocal
