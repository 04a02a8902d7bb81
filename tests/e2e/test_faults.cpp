// Faults, for real: a full disk (a small tmpfs) and failing calls (fsync, write, read: the
// LD_PRELOAD shim tests/tools/fault_shim.c) while a step's log or session.json is written or a
// replayed log is read, and a gnuplot killed by a signal. Each ends with exit 1, the path and the
// system's reason; the session is left as it was before the step, and a later run resumes it to
// the result of an unbroken one.
#include <gtest/gtest.h>
#include <sys/mount.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "tests/support/cli_support.hpp"
#include "tests/support/test_support.hpp"

namespace gyrocal {
namespace {

using nlohmann::json;
using testing::gyrocal;
using testing::TempDir;

// The binary with the fault shim preloaded and `faults` ("GYROCAL_FAULT_FSYNC=... ...") set.
testing::CommandResult gyrocal_with_faults(const std::string& faults, const std::string& args) {
  // A sanitized binary checks that its runtime is loaded first; the shim comes before it here.
  return testing::run_command(
      "env ASAN_OPTIONS=verify_asan_link_order=0:detect_leaks=0 "
      "LD_PRELOAD=" GYROCAL_FAULT_SHIM " " +
      faults + " " + GYROCAL_BINARY + " " + args);
}

json parsed(const std::string& text) {
  return json::parse(text);
}

int steps_done(const std::string& session) {
  int done = 0;
  const json stored = parsed(testing::read_text(session + "/session.json"));
  for (const auto& s : stored["steps"]) done += s["status"] == "done";
  return done;
}

void expect_no_part_files(const std::string& session) {
  for (const auto& e : std::filesystem::recursive_directory_iterator(session))
    EXPECT_NE(e.path().extension(), ".part") << e.path();
}

class Faults : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto unbroken =
        gyrocal("run --source sim,seed=5 --session " + dir_ / "unbroken" + " --json");
    ASSERT_EQ(unbroken.exit_code, 0) << unbroken.err;
    unbroken_ = parsed(unbroken.out);
    for (const auto& s : unbroken_["steps"]) ids_.push_back(s["id"]);
  }
  // The session resumed without faults ends as the unbroken run did, to the last bit.
  void expect_resumes_to_the_unbroken_result(const std::string& session) {
    const auto resumed = gyrocal("run --session " + session + " --json");
    ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
    const json j = parsed(resumed.out);
    EXPECT_EQ(j["gain"], unbroken_["gain"]);
    EXPECT_EQ(j["alpha_rad"], unbroken_["alpha_rad"]);
    EXPECT_EQ(j["bias_dps"], unbroken_["bias_dps"]);
    EXPECT_EQ(j["std"], unbroken_["std"]);
  }
  TempDir dir_;
  json unbroken_;
  std::vector<std::string> ids_;
};

TEST_F(Faults, AFailingFsyncOfAStepsLogLeavesTheSessionAsItWas) {
  const std::string session = dir_ / "s";
  const auto r = gyrocal_with_faults("GYROCAL_FAULT_FSYNC=steps/" + ids_[3] + ".csv.part",
                                     "run --source sim,seed=5 --session " + session);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(
      r.err.find("cannot flush " + session + "/steps/" + ids_[3] + ".csv.part: Input/output error"),
      std::string::npos)
      << r.err;
  EXPECT_EQ(steps_done(session), 3);
  expect_no_part_files(session);
  expect_resumes_to_the_unbroken_result(session);
}

TEST_F(Faults, AFailingFsyncOfSessionJsonKeepsThePreviousOne) {
  const std::string session = dir_ / "s";
  // The fifth save fails: the session was created and four steps stored... or fewer.
  const auto r = gyrocal_with_faults("GYROCAL_FAULT_FSYNC=session.json.part GYROCAL_FAULT_SKIP=4",
                                     "run --source sim,seed=5 --session " + session + " --json");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("cannot flush " + session + "/session.json.part: Input/output error"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(parsed(r.out)["error"]["code"], "io");  // --json: still one document
  EXPECT_EQ(steps_done(session), 3);
  expect_no_part_files(session);
  expect_resumes_to_the_unbroken_result(session);
}

TEST_F(Faults, AWriteThatFindsTheDiskFullNamesThePath) {
  const std::string session = dir_ / "s";
  const auto r = gyrocal_with_faults("GYROCAL_FAULT_WRITE=steps/" + ids_[5] + ".csv.part",
                                     "run --source sim,seed=5 --session " + session);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find(ids_[5] + ".csv.part: No space left on device"), std::string::npos) << r.err;
  EXPECT_EQ(steps_done(session), 5);
  expect_no_part_files(session);
  expect_resumes_to_the_unbroken_result(session);
}

// A real full disk: a 256 KiB tmpfs holds the session's first steps only (root mounts it; as
// another user the shim's ENOSPC above stands in).
TEST_F(Faults, ARealFullDiskStopsTheRunAndTheSessionResumesElsewhere) {
  if (::geteuid() != 0) GTEST_SKIP() << "mounting a tmpfs needs root (CI runs as root)";
  const std::string mount_point = dir_ / "small";
  std::filesystem::create_directories(mount_point);
  ASSERT_EQ(::mount("tmpfs", mount_point.c_str(), "tmpfs", 0, "size=256k"), 0)
      << std::strerror(errno);
  const std::string session = mount_point + "/s";
  const auto r = gyrocal("run --source sim,seed=5 --session " + session);
  const int done = steps_done(session);
  std::filesystem::copy(session, dir_ / "moved", std::filesystem::copy_options::recursive);
  ::umount(mount_point.c_str());
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("No space left on device"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(session), std::string::npos) << r.err;
  EXPECT_GT(done, 0);
  EXPECT_LT(done, 9);
  expect_no_part_files(dir_ / "moved");
  expect_resumes_to_the_unbroken_result(dir_ / "moved");
}

TEST_F(Faults, AReadErrorInAReplayedLogNamesTheFile) {
  const std::string log = dir_ / "unbroken/steps/" + ids_[2] + ".csv";
  const auto r = gyrocal_with_faults(
      "GYROCAL_FAULT_READ=" + log,
      "run --source replay:" + dir_ / "unbroken/steps" + " --session " + dir_ / "s");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find(log + ": read error: Input/output error"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir_ / "s/session.json"));  // nothing written
}

TEST_F(Faults, AnUnreadablePlanIsASystemFailureNotBadInput) {
  testing::write_text(dir_ / "plan.toml", gyrocal("plan show").out);
  const auto r = gyrocal_with_faults("GYROCAL_FAULT_READ=plan.toml",
                                     "plan check --plan " + dir_ / "plan.toml");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("Input/output error (a system failure"), std::string::npos) << r.err;
}

TEST_F(Faults, AGnuplotKilledByASignalIsSaidSo) {
  testing::write_text(dir_ / "bin/gnuplot", "#!/bin/sh\nkill -KILL $$\n");
  std::filesystem::permissions(dir_ / "bin/gnuplot", std::filesystem::perms::owner_all);
  const auto r =
      testing::run_command("env PATH=" + dir_ / "bin" + ":/usr/bin:/bin " + GYROCAL_BINARY +
                           " report --session " + dir_ / "unbroken" + " -o " + dir_ / "r.html");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("gnuplot was killed by a signal (Killed)"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("not installed"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace gyrocal
