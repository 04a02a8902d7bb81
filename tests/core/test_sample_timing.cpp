// SampleTiming on every shape of time stamps a logger writes: exact, coarse ticks, constant,
// jittered, with gaps, with a rate change, backwards.
#include "core/timing/sample_timing.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/base/random.hpp"

namespace gyrocal {
namespace {

SampleTiming timed(int n, double rate_hz, double tick_s = 0, double declared_hz = 0) {
  SampleTiming timing(declared_hz);
  for (int i = 0; i < n; ++i) {
    const double t = i / rate_hz;
    timing.add(tick_s > 0 ? std::floor(t / tick_s + 1e-9) * tick_s : t);
  }
  return timing;
}

TEST(SampleTiming, ExactStampsGiveTheRateAndDuration) {
  const SampleTiming t = timed(1000, 50);
  EXPECT_EQ(t.count(), 1000);
  EXPECT_NEAR(t.rate_hz(), 50, 1e-9);
  EXPECT_NEAR(t.duration_s(), 999 / 50.0, 1e-9);
  EXPECT_EQ(t.gaps(), 0);
  EXPECT_FALSE(t.coarse());
  EXPECT_EQ(t.repeated(), 0);
}

// 50 Hz stamped every 0.1 s: five rows a stamp. The rate and duration are those of the exact
// stamps, not of the ticks; no tick is a gap.
TEST(SampleTiming, CoarseTicksAreTheClocksResolution) {
  for (const double tick : {0.1, 0.07, 1.0}) {
    const SampleTiming t = timed(5000, 50, tick);
    EXPECT_TRUE(t.coarse()) << tick;
    EXPECT_NEAR(t.tick_s(), tick, 1e-9) << tick;
    EXPECT_NEAR(t.rate_hz(), 50, 50 * 2 * tick / 100) << tick;  // one tick in 100 s
    EXPECT_NEAR(t.duration_s(), 4999 / 50.0, 2 * tick) << tick;
    EXPECT_EQ(t.gaps(), 0) << tick;
    EXPECT_GT(t.repeated(), 2000) << tick;
  }
}

// The regression: more repeated stamps than the warm-up holds, then a few ticks. Never an
// out-of-bounds write (std::array::at in the warm-up), and a record too short to judge.
TEST(SampleTiming, ShortCoarseRecordsAndOnlyRepeats) {
  for (int n : {1, 2, 3, 16, 17, 40}) {
    const SampleTiming t = timed(n, 50, 0.1);
    EXPECT_EQ(t.count(), n);
    EXPECT_GE(t.rate_hz(), 0);
    EXPECT_GE(t.gaps(), 0);
  }
}

TEST(SampleTiming, ConstantTimeHasNoRate) {
  SampleTiming t;
  for (int i = 0; i < 100; ++i) t.add(3.0);
  EXPECT_EQ(t.rate_hz(), 0);
  EXPECT_EQ(t.duration_s(), 0);
  EXPECT_EQ(t.gaps(), 0);
  EXPECT_EQ(t.repeated(), 99);
}

TEST(SampleTiming, JitterIsNeitherAGapNorARateError) {
  Random rng(3);
  SampleTiming t;
  for (int i = 0; i < 10000; ++i) t.add(i / 100.0 + 0.0005 * rng.normal());  // 5 % of a period
  EXPECT_NEAR(t.rate_hz(), 100, 0.01);
  EXPECT_EQ(t.gaps(), 0);
}

TEST(SampleTiming, GapsAreCountedInSamplesForExactAndCoarseStamps) {
  SampleTiming exact;
  SampleTiming coarse;
  for (int i = 0; i < 3000; ++i) {
    if (i >= 1000 && i < 1010) continue;  // ten samples lost
    if (i >= 2000 && i < 2050) continue;  // fifty more, a whole second
    exact.add(i / 50.0);
    coarse.add(std::floor(i / 50.0 / 0.1 + 1e-9) * 0.1);
  }
  EXPECT_EQ(exact.gaps(), 60);
  EXPECT_NEAR(static_cast<double>(coarse.gaps()), 60, 5);  // to within a tick's rows
}

TEST(SampleTiming, AStampAgesAwayIsAHugeGapNotAnOverflow) {
  SampleTiming exact;
  for (int i = 0; i < 100; ++i) exact.add(i / 50.0);
  for (int i = 0; i < 50; ++i) exact.add(1e300 * (i + 1));  // each one saturates
  EXPECT_GT(exact.gaps(), 1'000'000'000'000);
  EXPECT_LT(exact.gaps(), 100'000'000'000'000);
  // A coarse clock's rate comes from its whole span, so the same stamps read as a slow record.
  SampleTiming coarse;
  for (int i = 0; i < 100; ++i) coarse.add(std::floor(i / 5.0) * 0.1);
  for (int i = 0; i < 50; ++i) coarse.add(1e300 * (i + 1));
  EXPECT_GE(coarse.gaps(), 0);
  EXPECT_LT(coarse.gaps(), 1'000'000'000'000);
}

TEST(SampleTiming, ADeclaredRateSetsTheNominalInterval) {
  SampleTiming t(100);
  for (int i = 0; i < 50; ++i) t.add(i / 50.0);  // every other sample missing
  EXPECT_EQ(t.gaps(), 49);
  EXPECT_NEAR(t.rate_hz(), 50, 1e-9);
}

// A logger that changes its rate part way: the rate is the record's average, and the slower
// half reads as gaps against the first half's interval.
TEST(SampleTiming, ARateChangeIsAveragedAndTheSlowerPartReadsAsGaps) {
  SampleTiming t;
  double time = 0;
  for (int i = 0; i < 1000; ++i, time += 0.01) t.add(time);
  for (int i = 0; i < 500; ++i, time += 0.02) t.add(time);
  EXPECT_NEAR(t.rate_hz(), 1499 / (1000 * 0.01 + 499 * 0.02), 1e-9);
  EXPECT_EQ(t.gaps(), 499);  // every interval of the second part but its first
}

TEST(SampleTiming, BackwardsStampsAreCountedNotUsed) {
  SampleTiming t;
  for (int i = 0; i < 100; ++i) t.add(i / 10.0);
  t.add(2.0);
  t.add(std::nan(""));
  EXPECT_EQ(t.backwards(), 2);
  EXPECT_NEAR(t.duration_s(), 9.9, 1e-12);
  EXPECT_EQ(t.gaps(), 0);
}

// A record timed in two parts at once, cut anywhere after the warm-up, is timed as a whole:
// the same count, rate, duration and gaps, a gap across the cut included; a repeated stamp or a
// coarse clock is refused.
TEST(SampleTiming, TwoPartsAppendedAreTheWhole) {
  std::vector<double> t;
  for (int i = 0; i < 400; ++i) t.push_back((i + (i >= 200 ? 3 : 0) + (i >= 301 ? 5 : 0)) / 100.0);
  for (double declared : {0.0, 100.0}) {
    SampleTiming whole(declared);
    for (double x : t) whole.add(x);
    for (size_t cut :
         {size_t{16}, size_t{100}, size_t{200}, size_t{201}, size_t{301}, size_t{399}}) {
      SampleTiming warm(declared);
      for (size_t i = 0; i <= SampleTiming::kWarmUp; ++i) warm.add(t[i]);
      SampleTiming first(declared), later = warm.continued();
      for (size_t i = 0; i < t.size(); ++i) (i < cut ? first : later).add(t[i]);
      ASSERT_TRUE(first.append(later)) << cut;
      EXPECT_EQ(first.count(), whole.count()) << cut;
      EXPECT_EQ(first.gaps(), whole.gaps()) << cut;
      EXPECT_EQ(first.gaps(), 8) << cut;
      EXPECT_EQ(first.rate_hz(), whole.rate_hz()) << cut;
      EXPECT_EQ(first.duration_s(), whole.duration_s()) << cut;
      EXPECT_EQ(first.t_last_s(), whole.t_last_s()) << cut;
    }
  }
  SampleTiming first = timed(50, 50), later = first.continued();
  later.add(first.t_last_s());  // the stamp before the cut, repeated
  later.add(first.t_last_s() + 0.02);
  EXPECT_FALSE(first.append(later));
  EXPECT_EQ(first.count(), 50);
  SampleTiming coarse = timed(200, 50, 0.1);
  EXPECT_FALSE(coarse.append(coarse.continued()));
}

}  // namespace
}  // namespace gyrocal
