// One recording of the whole bench: a segments file's text (io/formats/segments_file.hpp),
// and the plan's steps found in arbitrary samples (core/segment/step_finder.hpp).
#include <cmath>
#include <cstring>

#include "core/segment/step_finder.hpp"
#include "io/formats/segments_file.hpp"
#include "tests/fuzz/fuzz_targets.hpp"

namespace gyrocal::fuzz {

int segments_file(const uint8_t* data, size_t size) {
  auto segments = parse_segments(std::string(text_of(data, size)), "fuzz.csv");
  if (!segments) return 0;
  for (const Segment& s : *segments) {
    FUZZ_CHECK(!s.step.empty());
    FUZZ_CHECK(s.start_s >= 0 && s.end_s > s.start_s && std::isfinite(s.end_s));
  }
  (void)segments_for_plan(*segments, default_plan(), "fuzz.csv");
  return 0;
}

namespace {
// A small plan: two turning steps and a still one, five seconds each after a one-second window.
Plan small_plan() {
  Plan plan = default_plan();
  plan.steps.resize(3);
  plan.steps[2].role = StepRole::kStatic;
  for (Step& s : plan.steps) s.duration_s = 5;
  plan.turntable.static_window_s = 1;
  return plan;
}
}  // namespace

// Thirteen bytes a sample: the time step in milliseconds (one byte), the gyro (three int16,
// 0.1 °/s) and the accelerometer (three int16, 0.1 mg), little-endian; the first byte says
// whether the accelerometer is there.
int step_finder(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const bool accel = data[0] & 1;
  std::vector<Sample> samples;
  double t = 0;
  auto i16 = [&](size_t at) {
    int16_t v;
    std::memcpy(&v, data + at, 2);
    return static_cast<double>(v);
  };
  for (size_t at = 1; at + 13 <= size; at += 13) {
    Sample s;
    t += data[at] * 1e-3;
    s.t_s = t;
    for (int a = 0; a < 3; ++a) {
      s.gyro_dps[a] = 0.1 * i16(at + 1 + 2 * a);
      s.accel_g[a] = 1e-4 * i16(at + 7 + 2 * a);
    }
    samples.push_back(s);
  }
  static const Plan plan = small_plan();
  const StepFinding found = find_plan_steps(samples, plan, {.accel = accel});
  FUZZ_CHECK(found.steps.size() == plan.steps.size());
  bool all = true;
  for (const auto& f : found.steps) {
    all = all && f.has_value();
    if (!f) continue;
    FUZZ_CHECK(f->first < f->end && f->end <= samples.size());
    FUZZ_CHECK(f->start_s <= f->end_s);
  }
  // A recording with no problem has every step.
  FUZZ_CHECK(!found.matches() || all);
  return 0;
}

}  // namespace gyrocal::fuzz
