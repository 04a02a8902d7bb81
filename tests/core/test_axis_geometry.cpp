#include <gtest/gtest.h>

#include <cmath>

#include "core/model/axis.hpp"
#include "core/model/geometry.hpp"
#include "core/model/plan.hpp"

namespace gyrocal {
namespace {

TEST(Axis, ParsesSignedNames) {
  EXPECT_EQ(parse_axis("x")->unit(), Eigen::Vector3d::UnitX());
  EXPECT_EQ(parse_axis("-z")->unit(), -Eigen::Vector3d::UnitZ());
  EXPECT_EQ(parse_axis("+Y")->name(), "y");
  EXPECT_EQ(parse_axis("-y")->name(), "-y");
  EXPECT_FALSE(parse_axis("w"));
  EXPECT_FALSE(parse_axis("xy"));
  EXPECT_FALSE(parse_axis(""));
}

TEST(Geometry, UpAxisTiltsTowardTheSecondary) {
  Step s;
  s.principal = *parse_axis("x");
  s.secondary = *parse_axis("z");
  s.tilt_deg = 30;
  const Eigen::Vector3d u = up_axis(s);
  EXPECT_NEAR(u.x(), std::sqrt(3.0) / 2, 1e-15);
  EXPECT_NEAR(u.z(), 0.5, 1e-15);
  EXPECT_NEAR(u.norm(), 1, 1e-15);
  s.principal = *parse_axis("-x");
  EXPECT_NEAR(up_axis(s).x(), -std::sqrt(3.0) / 2, 1e-15);
}

TEST(Geometry, ClockwiseIsANegativeRateAboutUp) {
  Plan plan = default_plan();
  const Step& z0 = *plan.find_step("z-y-0");
  EXPECT_NEAR(nominal_rate_about_up_dps(plan, z0), -200.0, 1e-9);
  EXPECT_NEAR(true_rate_dps(z0, nominal_rate_about_up_dps(plan, z0)).z(), -200.0, 1e-9);
  plan.turntable.direction = Direction::kCcw;
  EXPECT_NEAR(nominal_rate_about_up_dps(plan, z0), 200.0, 1e-9);
  Step still = z0;
  still.role = StepRole::kStatic;
  EXPECT_EQ(nominal_rate_about_up_dps(plan, still), 0.0);
}

std::vector<std::string> plan_ids(const Plan& plan) {
  std::vector<std::string> ids;
  for (const Step& s : plan.steps) ids.push_back(s.id);
  return ids;
}

// The seed's nine, a still step for the gyro's biases, and the cube turned over on each face
// for the accelerometer's.
TEST(Plan, DefaultIsTheSeedsNineAStaticStepAndTheFlippedCube) {
  Plan plan = default_plan();
  ASSERT_EQ(plan.steps.size(), 13u);
  for (const char* axis : {"-z", "-y", "-x"}) {
    const Step& flip = plan.steps.back();
    EXPECT_EQ(flip.id, std::string("flip") + axis);
    EXPECT_EQ(flip.role, StepRole::kStatic);
    EXPECT_EQ(flip.principal, *parse_axis(axis));
    EXPECT_EQ(flip.tilt_deg, 0);
    EXPECT_EQ(flip.duration_s, 10);
    plan.steps.pop_back();
  }
  EXPECT_EQ(plan.steps.back().role, StepRole::kStatic);
  EXPECT_EQ(plan.steps.back().duration_s, 20);
  plan.steps.pop_back();
  EXPECT_EQ(plan_ids(plan), plan_ids(seed_plan()));
  EXPECT_EQ(builtin_plan("seed")->steps.size(), 9u);
  EXPECT_EQ(builtin_plan("default")->name, "default");
  EXPECT_FALSE(builtin_plan("other"));
}

TEST(Plan, SeedIsTheSeedsNineSteps) {
  const Plan plan = seed_plan();
  ASSERT_EQ(plan.steps.size(), 9u);
  const char* ids[] = {"x-z-0",  "x-z-30", "x-z-45", "y-x-0", "y-x-30",
                       "y-x-45", "z-y-0",  "z-y-30", "z-y-45"};
  for (size_t i = 0; i < 9; ++i) {
    EXPECT_EQ(plan.steps[i].id, ids[i]);
    EXPECT_EQ(plan.steps[i].duration_s, 20);
    EXPECT_EQ(plan.steps[i].role, StepRole::kCalibrate);
  }
  EXPECT_EQ(plan.steps[5].principal.name(), "y");
  EXPECT_EQ(plan.steps[5].secondary.name(), "x");
  EXPECT_EQ(plan.steps[5].tilt_deg, 45);
  EXPECT_TRUE(validate_plan(plan).ok());
}

TEST(Plan, ValidationNamesTheProblem) {
  Plan plan = default_plan();
  plan.steps[1].id = plan.steps[0].id;
  EXPECT_NE(validate_plan(plan).error().message.find("used twice"), std::string::npos);
  plan = default_plan();
  plan.steps[0].secondary = plan.steps[0].principal;
  EXPECT_NE(validate_plan(plan).error().message.find("perpendicular"), std::string::npos);
  plan = default_plan();
  plan.steps[0].id = "../evil";
  EXPECT_NE(validate_plan(plan).error().message.find("id must be"), std::string::npos);
  plan = default_plan();
  plan.steps[2].duration_s = 0;
  EXPECT_NE(validate_plan(plan).error().message.find("duration_s"), std::string::npos);
}

}  // namespace
}  // namespace gyrocal
