// StampRetimer: samples of a coarse clock timed on the line through its ticks, exact stamps
// untouched, gaps and the record's ends handled.
#include "core/timing/stamp_retimer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace gyrocal {
namespace {

std::vector<Sample> retimed(const std::vector<double>& stamps) {
  StampRetimer retimer;
  std::vector<Sample> out;
  for (double t : stamps) {
    Sample s;
    s.t_s = t;
    retimer.add(s, out);
  }
  retimer.finish(out);
  return out;
}

std::vector<double> floor_stamps(int n, double rate_hz, double tick_s, double start_s = 0) {
  std::vector<double> t;
  for (int i = 0; i < n; ++i)
    t.push_back(std::floor((start_s + i / rate_hz) / tick_s + 1e-9) * tick_s);
  return t;
}

TEST(StampRetimer, ExactStampsPassUnchanged) {
  std::vector<double> t;
  for (int i = 0; i < 500; ++i) t.push_back(i * 0.013 + (i > 300 ? 0.5 : 0));
  const auto out = retimed(t);
  ASSERT_EQ(out.size(), t.size());
  for (size_t i = 0; i < t.size(); ++i) EXPECT_EQ(out[i].t_s, t[i]);
}

// 50 Hz under clocks of 0.07, 0.1 and 1 s, starting mid-tick: the times are the true ones
// but for one offset (below a sample period), with a spread far below it; each stays inside
// its tick.
TEST(StampRetimer, CoarseTicksAreTimedOnTheLine) {
  for (const double tick : {0.07, 0.1, 1.0}) {
    const double start = 0.033, dt = 0.02;
    const auto stamps = floor_stamps(6000, 50, tick, start);
    const auto out = retimed(stamps);
    ASSERT_EQ(out.size(), stamps.size());
    double sum = 0, sum2 = 0;
    for (size_t i = 0; i < out.size(); ++i) {
      const double error = out[i].t_s - (start + static_cast<double>(i) * dt);
      sum += error;
      sum2 += error * error;
      EXPECT_GE(out[i].t_s, stamps[i]) << tick << " row " << i;
      if (i > 0) {
        EXPECT_GT(out[i].t_s, out[i - 1].t_s) << tick << " row " << i;
      }
    }
    const double mean = sum / static_cast<double>(out.size());
    const double spread = std::sqrt(sum2 / static_cast<double>(out.size()) - mean * mean);
    EXPECT_LT(std::abs(mean), dt) << tick;
    EXPECT_LT(spread, dt / 10) << tick;
  }
}

TEST(StampRetimer, AGapKeepsEveryRowInsideItsTick) {
  std::vector<double> stamps = floor_stamps(1000, 50, 0.1);
  const auto later = floor_stamps(1000, 50, 0.1, 30.0);
  stamps.insert(stamps.end(), later.begin(), later.end());
  const auto out = retimed(stamps);
  ASSERT_EQ(out.size(), stamps.size());
  for (size_t i = 0; i < out.size(); ++i) {
    EXPECT_GE(out[i].t_s, stamps[i]) << i;
    // Inside the tick: before the next stamp.
    EXPECT_LT(out[i].t_s, stamps[i] + 0.1 + 1e-9) << i;
    if (i > 0) {
      EXPECT_GE(out[i].t_s, out[i - 1].t_s) << i;
    }
  }
}

TEST(StampRetimer, ConstantStampsAndShortRecordsComeOutWhole) {
  EXPECT_TRUE(retimed({}).empty());
  EXPECT_EQ(retimed({1.0}).size(), 1u);
  const auto constant = retimed(std::vector<double>(100, 2.0));
  ASSERT_EQ(constant.size(), 100u);
  for (const Sample& s : constant) EXPECT_EQ(s.t_s, 2.0);
  const auto two_ticks = retimed({0, 0, 0, 0.1, 0.1});
  ASSERT_EQ(two_ticks.size(), 5u);
  for (size_t i = 1; i < 5; ++i) EXPECT_GE(two_ticks[i].t_s, two_ticks[i - 1].t_s);
}

TEST(StampRetimer, SaysTheTickAndTheRowsPerTick) {
  StampRetimer retimer;
  std::vector<Sample> out;
  for (double t : floor_stamps(1000, 50, 0.1)) {
    Sample s;
    s.t_s = t;
    retimer.add(s, out);
  }
  retimer.finish(out);
  EXPECT_EQ(retimer.repeated(), 800);
  EXPECT_NEAR(*retimer.tick_s(), 0.1, 1e-9);
  EXPECT_NEAR(*retimer.rows_per_tick(), 5, 1e-9);
  EXPECT_EQ(retimer.held(), 0u);
}

}  // namespace
}  // namespace gyrocal
