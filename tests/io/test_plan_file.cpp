#include <gtest/gtest.h>

#include "io/formats/plan_file.hpp"

namespace gyrocal {
namespace {

TEST(PlanFile, DefaultPlanRoundTripsThroughToml) {
  const Plan plan = default_plan();
  const std::string text = plan_to_toml(plan);
  auto parsed = parse_plan(text, "plan.toml");
  ASSERT_TRUE(parsed.ok()) << parsed.error().message;
  EXPECT_EQ(plan_to_toml(*parsed), text);
  ASSERT_EQ(parsed->steps.size(), 13u);
  EXPECT_EQ(parsed->steps[8].id, "z-y-45");
  EXPECT_EQ(parsed->steps[9].role, StepRole::kStatic);
  EXPECT_EQ(parsed->steps[12].id, "flip-z");
  EXPECT_EQ(parsed->steps[12].principal, *parse_axis("-z"));
  EXPECT_NEAR(parsed->turntable.rpm, 100.0 / 3, 1e-12);
  EXPECT_EQ(load_plan("seed")->steps.size(), 9u);
}

// A name with quotes, backslashes, a newline or a control character is written escaped, so
// the file parses back to the same name (a fuzzer found the unescaped one).
TEST(PlanFile, ANameOfAnyCharactersRoundTrips) {
  Plan plan = seed_plan();
  plan.name = "bench \"B\" \\ 2\nüber\x01";
  const std::string text = plan_to_toml(plan);
  auto parsed = parse_plan(text, "plan.toml");
  ASSERT_TRUE(parsed.ok()) << parsed.error().message << "\n" << text;
  EXPECT_EQ(parsed->name, plan.name);
  EXPECT_EQ(plan_to_toml(*parsed), text);
}

// fit.accept_weak: a list of group names, written back as read; anything else is refused by name.
TEST(PlanFile, AcceptWeakIsAListOfGroups) {
  Plan plan = seed_plan();
  plan.fit.accept_weak = {ParamBlock::kBias};
  const std::string text = plan_to_toml(plan);
  EXPECT_NE(text.find("accept_weak = [\"bias\"]"), std::string::npos);
  auto parsed = parse_plan(text, "plan.toml");
  ASSERT_TRUE(parsed.ok()) << parsed.error().message;
  ASSERT_EQ(parsed->fit.accept_weak.size(), 1u);
  EXPECT_TRUE(parsed->fit.accepts_weak(ParamBlock::kBias));
  EXPECT_FALSE(parsed->fit.accepts_weak(ParamBlock::kGain));
  for (const char* bad :
       {"accept_weak = \"bias\"", "accept_weak = [\"biases\"]", "accept_weak = [1]"}) {
    auto refused = parse_plan(std::string("[fit]\n") + bad +
                                  "\n[[step]]\nid = \"a\"\n"
                                  "principal = \"z\"\nsecondary = \"x\"\n",
                              "weak.toml");
    ASSERT_FALSE(refused.ok()) << bad;
    EXPECT_NE(refused.error().message.find("weak.toml:2: accept_weak must be a list of groups"),
              std::string::npos)
        << refused.error().message;
  }
}

TEST(PlanFile, ReadsEveryField) {
  const char* text = R"(
name = "flipped"
[turntable]
rpm = 45
direction = "ccw"
rpm_std_pct = 1.0
placement_std_deg = 0.2
[fit]
p_value_min = 0.01
suspect_sigma = 5
[[step]]
id = "down"
principal = "-z"
secondary = "x"
tilt_deg = 30
duration_s = 10
role = "validate"
rpm = 44.9
[[step]]
id = "still"
principal = "z"
secondary = "y"
role = "static"
duration_s = 3600
)";
  auto plan = parse_plan(text, "p.toml");
  ASSERT_TRUE(plan.ok()) << plan.error().message;
  EXPECT_EQ(plan->name, "flipped");
  EXPECT_EQ(plan->turntable.direction, Direction::kCcw);
  EXPECT_EQ(plan->turntable.rpm, 45);
  EXPECT_EQ(plan->fit.suspect_sigma, 5);
  EXPECT_EQ(plan->steps[0].principal.name(), "-z");
  EXPECT_EQ(plan->steps[0].role, StepRole::kValidate);
  EXPECT_EQ(*plan->steps[0].rpm, 44.9);
  EXPECT_EQ(plan->steps[1].role, StepRole::kStatic);
  EXPECT_EQ(plan->steps[1].tilt_deg, 0);
}

struct BadPlan {
  const char* text;
  const char* expected;
};
class PlanErrors : public ::testing::TestWithParam<BadPlan> {};

TEST_P(PlanErrors, NameTheLineAndTheFix) {
  auto plan = parse_plan(GetParam().text, "my.toml");
  ASSERT_FALSE(plan.ok());
  EXPECT_NE(plan.error().message.find(GetParam().expected), std::string::npos)
      << plan.error().message;
}

INSTANTIATE_TEST_SUITE_P(
    Bad, PlanErrors,
    ::testing::Values(
        BadPlan{"name = \"x\"\n[turntable]\nrmp = 33\n",
                "my.toml:3: unknown key 'rmp' in [turntable]"},
        BadPlan{"[[step]]\nid = \"a\"\nprincipal = \"q\"\nsecondary = \"x\"\n",
                "my.toml:3: principal 'q' is not one of"},
        BadPlan{"[[step]]\nid = \"a\"\nprincipal = \"x\"\n", "needs secondary"},
        BadPlan{"[[step]]\nid = \"a\"\nprincipal = \"x\"\nsecondary = \"z\"\ntilt_deg = \"30\"\n",
                "my.toml:5: tilt_deg must be a number"},
        BadPlan{"[[step]]\nid = \"a\"\nprincipal = \"x\"\nsecondary = \"z\"\nrole = \"calib\"\n",
                "role 'calib'"},
        BadPlan{"[turntable]\ndirection = \"left\"\n", "direction 'left' is not cw or ccw"},
        BadPlan{"name = \"x\"\n", "the plan has no steps"}, BadPlan{"name = \n", "my.toml:1:"},
        BadPlan{"[[step]]\nid = \"a\"\nprincipal = \"x\"\nsecondary = \"x\"\n", "perpendicular"},
        BadPlan{"[checks]\nlsb_dps = 0\n", "my.toml:2: lsb_dps must be a positive number"}));

TEST(PlanFile, TheLsbIsUndeclaredUnlessGiven) {
  EXPECT_FALSE(default_plan().checks.lsb_dps.has_value());
  const std::string text = plan_to_toml(default_plan());
  EXPECT_NE(text.find("# lsb_dps ="), std::string::npos) << text;
  EXPECT_FALSE(parse_plan(text, "p.toml")->checks.lsb_dps.has_value());
  Plan declared = default_plan();
  declared.checks.lsb_dps = 0.061;
  const auto back = parse_plan(plan_to_toml(declared), "p.toml");
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(back->checks.lsb_dps, 0.061);
}

TEST(PlanFile, MissingFileIsNamed) {
  auto plan = load_plan("/nonexistent/plan.toml");
  ASSERT_FALSE(plan.ok());
  EXPECT_NE(plan.error().message.find("/nonexistent/plan.toml"), std::string::npos);
  EXPECT_TRUE(load_plan("default").ok());
}

}  // namespace
}  // namespace gyrocal
