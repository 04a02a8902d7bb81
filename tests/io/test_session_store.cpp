#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include "io/files/atomic_file.hpp"
#include "io/files/content_hash.hpp"
#include "io/session/session_store.hpp"
#include "tests/support/test_support.hpp"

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
  ASSERT_EQ(store->data().steps.size(), default_plan().steps.size());
  StepRecord& r = store->data().steps[2];
  r.status = StepStatus::kDone;
  r.capture.n = 1000;
  r.capture.mean_dps = {-1.5, 2.25, -198.0};
  r.capture.sem_dps = {0.01, 0.02, 0.03};
  r.capture.temp_mean_c = 24.5;
  r.reference = {-200.6, 0.005, RateSource::kMagnetometer};
  r.magnetometer = MagnetometerRate{-200.6, 0.005, 22, 0.4, 11.1};
  r.raw_file = "steps/x-z-45.csv";
  r.raw_xxh3 = 0x00c0ffee12345678;
  r.raw_kept = KeptAs::kHardLink;
  r.static_window = StaticWindow{150,
                                 2.98,
                                 41.5,
                                 40.0,
                                 {0.01, -0.02, 1.003},
                                 {2e-4, 3e-4, 2.5e-4},
                                 {0.02, -0.03, 0.05},
                                 {0.0125, 0.0115, 0.013},
                                 {0.41, 0.375, 0.4},
                                 24.125,
                                 0.0021,
                                 0.0008};
  r.mag_readings = {{1.5, -2.25, 30}, {-4, 8.125, 31}};
  StepChecks checks;
  checks.pose = {CheckStatus::kPass, 0.5, 7.5, "x up"};
  checks.stillness = {CheckStatus::kWarn, 0.007, 0.02, "the cube moved: 7 mg"};
  r.checks = checks;
  ASSERT_TRUE(store->save().ok());

  auto reopened = SessionStore::open(dir / "s");
  ASSERT_TRUE(reopened.ok()) << reopened.error().message;
  const SessionData& d = reopened->data();
  EXPECT_EQ(d.source_spec, "sim,seed=4");
  EXPECT_EQ(*d.operator_rpm, 33.4);
  EXPECT_EQ(d.plan.steps.size(), default_plan().steps.size());
  EXPECT_EQ(d.steps[2].status, StepStatus::kDone);
  EXPECT_EQ(d.steps[2].capture.mean_dps, r.capture.mean_dps);
  EXPECT_EQ(*d.steps[2].capture.temp_mean_c, 24.5);
  EXPECT_EQ(d.steps[2].reference.source, RateSource::kMagnetometer);
  EXPECT_EQ(d.steps[2].magnetometer->turns, 11.1);
  EXPECT_EQ(d.steps[2].raw_xxh3, 0x00c0ffee12345678u);
  EXPECT_EQ(d.steps[2].raw_kept, KeptAs::kHardLink);
  ASSERT_TRUE(d.steps[2].static_window);
  EXPECT_EQ(d.steps[2].static_window->n, 150);
  EXPECT_EQ(d.steps[2].static_window->accel_mean_g, r.static_window->accel_mean_g);
  EXPECT_EQ(d.steps[2].static_window->accel_sem_g, r.static_window->accel_sem_g);
  EXPECT_EQ(d.steps[2].static_window->gyro_mean_dps, r.static_window->gyro_mean_dps);
  EXPECT_EQ(d.steps[2].static_window->gyro_sem_dps, r.static_window->gyro_sem_dps);
  EXPECT_EQ(d.steps[2].static_window->clock_start_s, r.static_window->clock_start_s);
  EXPECT_EQ(d.steps[2].static_window->accel_motion_g, r.static_window->accel_motion_g);
  EXPECT_EQ(d.steps[2].static_window->t_s, 41.5);
  EXPECT_EQ(d.steps[2].static_window->mag_std, r.static_window->mag_std);
  EXPECT_EQ(d.steps[2].static_window->temp_c, 24.125);
  EXPECT_EQ(d.steps[2].mag_readings, r.mag_readings);
  ASSERT_TRUE(d.steps[2].checks);
  EXPECT_EQ(d.steps[2].checks->pose.reason, "x up");
  // Every check, the stillness one too: a resumed session's verdict names the cube's motion.
  EXPECT_EQ(d.steps[2].checks->stillness.status, CheckStatus::kWarn);
  EXPECT_EQ(d.steps[2].checks->stillness.value, 0.007);
  EXPECT_EQ(d.steps[2].checks->stillness.reason, "the cube moved: 7 mg");
  EXPECT_FALSE(d.steps[1].static_window);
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

ino_t inode_of(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 ? st.st_ino : 0;
}

// On one file system a kept file is the same file (nothing written); across file systems it is
// a copy; either way the destination holds the source's bytes and nothing is left half-made.
TEST(KeepFile, LinksOnOneFileSystemAndCopiesAcrossThem) {
  testing::TempDir dir;
  const std::string text = "t,gx,gy,gz\n0,1,2,3\n0.02,1,2,3\n";
  testing::write_text(dir / "log.csv", text);
  auto kept = keep_file_atomic(dir / "log.csv", dir / "kept.csv");
  ASSERT_TRUE(kept.ok()) << kept.error().message;
  EXPECT_EQ(*kept, KeptAs::kHardLink);
  EXPECT_EQ(inode_of(dir / "kept.csv"), inode_of(dir / "log.csv"));
  EXPECT_FALSE(std::filesystem::exists(dir / "kept.csv.part"));
  // Again over itself (a session replayed into itself): nothing to do, nothing left behind.
  kept = keep_file_atomic(dir / "kept.csv", dir / "kept.csv");
  ASSERT_TRUE(kept.ok()) << kept.error().message;
  EXPECT_EQ(testing::read_text(dir / "kept.csv"), text);
  EXPECT_FALSE(std::filesystem::exists(dir / "kept.csv.part"));

  struct stat tmp {
  }, shm{};
  if (::stat("/dev/shm", &shm) != 0 || ::stat(dir.path().c_str(), &tmp) != 0 ||
      tmp.st_dev == shm.st_dev)
    GTEST_SKIP() << "no second file system to copy across";
  const std::string elsewhere = "/dev/shm/gyrocal-keep-" + std::to_string(::getpid()) + ".csv";
  testing::write_text(elsewhere, text);
  kept = keep_file_atomic(elsewhere, dir / "copied.csv");
  std::filesystem::remove(elsewhere);
  ASSERT_TRUE(kept.ok()) << kept.error().message;
  EXPECT_NE(*kept, KeptAs::kHardLink);
  EXPECT_EQ(testing::read_text(dir / "copied.csv"), text);
  EXPECT_FALSE(std::filesystem::exists(dir / "copied.csv.part"));
}

TEST(KeepFile, AMissingSourceIsNamed) {
  testing::TempDir dir;
  auto kept = keep_file_atomic(dir / "nope.csv", dir / "kept.csv");
  ASSERT_FALSE(kept.ok());
  EXPECT_NE(kept.error().message.find(dir / "nope.csv"), std::string::npos);
}

TEST(ContentHash, StreamedEqualsWholeAndSeesEveryByte) {
  testing::TempDir dir;
  std::string text(3'000'001, 'a');
  for (size_t i = 0; i < text.size(); i += 7) text[i] = static_cast<char>('0' + i % 10);
  testing::write_text(dir / "f", text);
  ContentHash streamed;
  for (size_t i = 0; i < text.size(); i += 4096)
    streamed.update(text.data() + i, std::min<size_t>(4096, text.size() - i));
  auto whole = hash_file(dir / "f");
  ASSERT_TRUE(whole.ok());
  EXPECT_EQ(*whole, streamed.digest());
  text[1'500'000] ^= 1;
  testing::write_text(dir / "f", text);
  EXPECT_NE(*hash_file(dir / "f"), streamed.digest());
  EXPECT_EQ(hash_hex(0xabc), "0000000000000abc");
}

}  // namespace
}  // namespace gyrocal
