#include <gtest/gtest.h>

#include "io/session/session_store.hpp"
#include "test_support.hpp"

namespace gyrocal {
namespace {

TEST(SessionStore, CreatesAndReopensTheSameSession) {
  testing::TempDir dir;
  SessionData data;
  data.plan = default_plan();
  data.source_spec = "sim,seed=4";
  data.operator_rpm = 33.4;
  auto store = SessionStore::create(dir / "s", data);
  ASSERT_TRUE(store.ok()) << store.error().message;
  ASSERT_EQ(store->data().steps.size(), 9u);
  StepRecord& r = store->data().steps[2];
  r.status = StepStatus::kDone;
  r.capture.n = 1000;
  r.capture.mean_dps = {-1.5, 2.25, -198.0};
  r.capture.sem_dps = {0.01, 0.02, 0.03};
  r.capture.temp_mean_c = 24.5;
  r.reference = {-200.6, 0.005, RateSource::kMagnetometer};
  r.magnetometer = MagnetometerRate{-200.6, 0.005, 22, 0.4, 11.1};
  r.raw_file = "steps/x-z-45.csv";
  ASSERT_TRUE(store->save().ok());

  auto reopened = SessionStore::open(dir / "s");
  ASSERT_TRUE(reopened.ok()) << reopened.error().message;
  const SessionData& d = reopened->data();
  EXPECT_EQ(d.source_spec, "sim,seed=4");
  EXPECT_EQ(*d.operator_rpm, 33.4);
  EXPECT_EQ(d.plan.steps.size(), 9u);
  EXPECT_EQ(d.steps[2].status, StepStatus::kDone);
  EXPECT_EQ(d.steps[2].capture.mean_dps, r.capture.mean_dps);
  EXPECT_EQ(*d.steps[2].capture.temp_mean_c, 24.5);
  EXPECT_EQ(d.steps[2].reference.source, RateSource::kMagnetometer);
  EXPECT_EQ(d.steps[2].magnetometer->turns, 11.1);
  EXPECT_EQ(d.steps[0].status, StepStatus::kPending);
  EXPECT_FALSE(std::filesystem::exists(dir / "s/session.json.part"));
}

TEST(SessionStore, RejectsWhatIsNotASession) {
  testing::TempDir dir;
  EXPECT_FALSE(SessionStore::open(dir.path()).ok());
  testing::write_text(dir / "session.json", "{\"format\": \"something\"}");
  auto r = SessionStore::open(dir.path());
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("not a gyrocal session"), std::string::npos);
  testing::write_text(dir / "session.json", "{\"format\": \"gyrocal-session\", \"version\": 99}");
  r = SessionStore::open(dir.path());
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("newer"), std::string::npos);
  testing::write_text(dir / "session.json", "{broken");
  EXPECT_NE(SessionStore::open(dir.path()).error().message.find("damaged"), std::string::npos);
}

}  // namespace
}  // namespace gyrocal
