// The plan's steps found in one recording of the whole simulated bench: with the handling
// between steps, a gyro whose bias is tens of °/s, no accelerometer, a cube off the platter's
// axis, a touch on the platter, and the recordings that do not match the plan.
#include <gtest/gtest.h>

#include <memory>

#include "core/model/geometry.hpp"
#include "core/segment/step_finder.hpp"
#include "io/sources/sim_config.hpp"
#include "io/sources/sim_source.hpp"
#include "io/sources/source_spec.hpp"
#include "tests/support/whole_session.hpp"

namespace gyrocal {
namespace {

struct Recording {
  std::vector<Sample> samples;
  Channels channels;
};

Recording record(const std::string& spec, const Plan& plan) {
  auto parsed = parse_source_spec(spec);
  EXPECT_TRUE(parsed.ok());
  auto config = sim_config_from_spec(*parsed);
  EXPECT_TRUE(config.ok()) << config.error().message;
  SimSource sim(*config, spec);
  Recording r;
  r.samples = testing::whole_session(sim, plan);
  r.channels = sim.channels();
  return r;
}

// Every step found, each where the simulator put it: a rotating step's turning for its
// duration after its static window; a static step's duration, with the second the cube rests
// before and after it (the handling's).
void expect_every_step_found(const StepFinding& found, const Plan& plan, const std::string& what) {
  ASSERT_TRUE(found.matches()) << what << ": " << found.problems.front();
  ASSERT_EQ(found.steps.size(), plan.steps.size());
  for (size_t i = 0; i < plan.steps.size(); ++i) {
    const Step& step = plan.steps[i];
    ASSERT_TRUE(found.steps[i]) << what << ": " << step.id;
    const FoundStep& f = *found.steps[i];
    if (step.role == StepRole::kStatic) {
      EXPECT_GE(f.still_s, step.duration_s - 0.5) << what << ": " << step.id;
      EXPECT_LE(f.still_s, step.duration_s + 2.5) << what << ": " << step.id;
    } else {
      EXPECT_NEAR(f.turning_s, step.duration_s, 0.6) << what << ": " << step.id;
      EXPECT_GE(f.still_s, plan.turntable.static_window_s) << what << ": " << step.id;
    }
  }
}

TEST(StepFinder, FindsEveryStepOfTheDefaultPlanWithTheHandlingBetween) {
  const Plan plan = default_plan();
  for (int seed : {1, 2, 3}) {
    const Recording r = record("sim,seed=" + std::to_string(seed), plan);
    const StepFinding found = find_plan_steps(r.samples, plan, r.channels);
    expect_every_step_found(found, plan, "seed " + std::to_string(seed));
    // Found in order, none overlapping the next.
    for (size_t i = 1; i < plan.steps.size(); ++i)
      EXPECT_LE(found.steps[i - 1]->end, found.steps[i]->first) << plan.steps[i].id;
  }
}

TEST(StepFinder, AFactoryBiasNoAccelerometerAnOffAxisCubeAndATouchChangeNothing) {
  const Plan plan = default_plan();
  // The ITG-3200's ±40 °/s zero-rate offset, whole.
  expect_every_step_found(find_plan_steps(record("sim,seed=4,bx=38,by=-40,bz=25", plan).samples,
                                          plan, {.accel = true, .mag = true}),
                          plan, "a 40 °/s bias");
  // The ADXL345's offsets at their datasheet limits (±150 mg on x and y, ±250 mg on z): raw
  // gravity 19° off on a flipped face, taken out with what the rotating placements show.
  const Recording offsets = record("sim,seed=3,accel_bx=0.15,accel_by=-0.15,accel_bz=0.25", plan);
  expect_every_step_found(find_plan_steps(offsets.samples, plan, offsets.channels), plan,
                          "accelerometer offsets");
  const Recording gyro_only = record("sim,seed=5,accel=0,mag=0,bx=-30", plan);
  EXPECT_FALSE(gyro_only.channels.accel);
  expect_every_step_found(find_plan_steps(gyro_only.samples, plan, gyro_only.channels), plan,
                          "the gyro alone");
  // 8 cm off the axis: 0.1 g toward it while turning, none while still.
  const Recording off_axis = record("sim,seed=6,radius_m=0.08", plan);
  expect_every_step_found(find_plan_steps(off_axis.samples, plan, off_axis.channels), plan,
                          "off the axis");
  // No handling at all: each step's first sample follows the last one's, the cube on another
  // face (a static step turned over straight into its flipped one).
  const Recording jumps = record("sim,seed=13,setup_s=0", plan);
  expect_every_step_found(find_plan_steps(jumps.samples, plan, jumps.channels), plan,
                          "back to back");
  // A hand on the platter for half a second, 8 s into every turning: kept inside the step,
  // where the rpm check judges it.
  const Recording touched = record("sim,seed=7,touch_at_s=8,touch_s=0.5,touch_pct=20", plan);
  expect_every_step_found(find_plan_steps(touched.samples, plan, touched.channels), plan,
                          "touched");
}

Plan with_steps(const Plan& plan, const std::vector<std::string>& ids) {
  Plan out = plan;
  out.steps.clear();
  for (const std::string& id : ids)
    for (const Step& s : plan.steps)
      if (s.id == id) out.steps.push_back(s);
  return out;
}

std::vector<std::string> ids_of(const Plan& plan) {
  std::vector<std::string> ids;
  for (const Step& s : plan.steps) ids.push_back(s.id);
  return ids;
}

TEST(StepFinder, ARecordingThatDoesNotMatchThePlanSaysWhereAndWhy) {
  const Plan plan = default_plan();
  std::vector<std::string> ids = ids_of(plan);
  // A step missing.
  std::vector<std::string> missing = ids;
  missing.erase(missing.begin() + 4);
  StepFinding found = find_plan_steps(record("sim,seed=8", with_steps(plan, missing)).samples, plan,
                                      {.accel = true, .mag = true});
  ASSERT_EQ(found.problems.size(), 1u);
  EXPECT_NE(found.problems[0].find("step " + ids[4] + " ("), std::string::npos)
      << found.problems[0];
  EXPECT_NE(found.problems[0].find("is not in the recording"), std::string::npos);
  EXPECT_FALSE(found.steps[4]);
  // Two swapped.
  std::vector<std::string> swapped = ids;
  std::swap(swapped[1], swapped[6]);
  found = find_plan_steps(record("sim,seed=8", with_steps(plan, swapped)).samples, plan,
                          {.accel = true, .mag = true});
  ASSERT_EQ(found.problems.size(), 2u) << found.problems[0];
  for (const std::string& p : found.problems)
    EXPECT_NE(p.find("out of the plan's order"), std::string::npos) << p;
  // One extra: the first step turned twice.
  std::vector<std::string> extra = ids;
  Plan doubled = plan;
  Step again = plan.steps[0];
  again.id = "again";
  doubled.steps.insert(doubled.steps.begin() + 3, again);
  found =
      find_plan_steps(record("sim,seed=8", doubled).samples, plan, {.accel = true, .mag = true});
  ASSERT_EQ(found.problems.size(), 1u);
  EXPECT_NE(found.problems[0].find("which no step of the plan takes"), std::string::npos)
      << found.problems[0];
  // One too short: 12 s where the plan asks 20.
  Plan shortened = plan;
  shortened.steps[7].duration_s = 12;
  found =
      find_plan_steps(record("sim,seed=8", shortened).samples, plan, {.accel = true, .mag = true});
  ASSERT_EQ(found.problems.size(), 1u);
  EXPECT_NE(found.problems[0].find("step " + ids[7] + " is too short: 1"), std::string::npos)
      << found.problems[0];
  EXPECT_NE(found.problems[0].find("the plan asks 20 s"), std::string::npos);
}

TEST(StepFinder, AStillStretchNoStaticStepTakesIsAPause) {
  // The cube resting on its next face for a minute before the step: part of that step's
  // static window; resting after the turning: a pause.
  const Plan plan = default_plan();
  const Recording r = record("sim,seed=9,setup_s=120", plan);
  const StepFinding found = find_plan_steps(r.samples, plan, r.channels);
  expect_every_step_found(found, plan, "long pauses");
  size_t pauses = 0;
  for (const std::string& line : found.table) pauses += line.ends_with("pause");
  EXPECT_GE(pauses, 8u);
}

}  // namespace
}  // namespace gyrocal
