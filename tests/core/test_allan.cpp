#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "core/base/distributions.hpp"
#include "core/base/random.hpp"
#include "core/noise/allan.hpp"

namespace gyrocal {
namespace {

// NIST SP 1065 §12.4: the 1000-point test data set, white FM from the prime-modulus generator
// n_{i+1} = 16807·n_i mod 2147483647, n_0 = 1234567890, y_i = n_i / 2147483647, τ0 = 1 s.
std::vector<double> nist_1000_point() {
  std::vector<double> y;
  uint64_t n = 1234567890;
  for (int i = 0; i < 1000; ++i) {
    y.push_back(static_cast<double>(n) / 2147483647.0);
    n = (16807 * n) % 2147483647;
  }
  return y;
}

TEST(Allan, MatchesNistSp1065ReferenceValues) {
  const auto curve = overlapping_allan_deviation(nist_1000_point(), 1.0, {1, 10, 100});
  ASSERT_EQ(curve.size(), 3u);
  // SP 1065 Table 31 (overlapping Allan deviation of the 1000-point set).
  EXPECT_NEAR(curve[0].adev, 2.922319e-01, 5e-7);
  EXPECT_NEAR(curve[1].adev, 9.159953e-02, 5e-8);
  EXPECT_NEAR(curve[2].adev, 3.241343e-02, 5e-8);
  EXPECT_EQ(curve[1].tau_s, 10);
  for (const auto& p : curve) {
    EXPECT_LT(p.ci_low, p.adev);
    EXPECT_GT(p.ci_high, p.adev);
  }
}

// The NBS14 9-point frequency record (Riley; SP 1065 §12.4): overlapping Allan deviation
// 91.22945 at τ = 1 and 85.95287 at τ = 2.
TEST(Allan, MatchesTheNbs14Values) {
  const std::vector<double> y = {892, 809, 823, 798, 671, 644, 883, 903, 677};
  const auto curve = overlapping_allan_deviation(y, 1.0, {1, 2});
  ASSERT_EQ(curve.size(), 2u);
  EXPECT_NEAR(curve[0].adev, 91.22945, 5e-5);
  EXPECT_NEAR(curve[1].adev, 85.95287, 5e-5);
}

TEST(Allan, ConfidenceIntervalsCoverTheTruth) {
  // White noise of density 0.01 /√Hz at 100 Hz: σ(τ) = 0.01/√τ. The 68 % interval must hold
  // the truth about 68 % of the time.
  int inside = 0, total = 0;
  for (uint64_t seed = 1; seed <= 30; ++seed) {
    Random rng(seed);
    std::vector<double> y(20000);
    for (double& v : y) v = 0.01 * std::sqrt(100.0) * rng.normal();
    for (const auto& p : overlapping_allan_deviation(y, 100, {1, 4, 16, 64, 256, 1024})) {
      const double truth = 0.01 / std::sqrt(p.tau_s);
      inside += p.ci_low <= truth && truth <= p.ci_high;
      ++total;
    }
  }
  EXPECT_GT(inside, 0.58 * total);
  EXPECT_LT(inside, 0.80 * total);
}

// Every version of the sums the curve is made of gives the same bits, at every length (the
// chains' remainders) and offset, so that a result does not depend on the CPU it ran on.
TEST(Allan, EverySecondDifferenceSumGivesTheSameBits) {
  Random rng(11);
  std::vector<double> sums(5000);
  double s = 0;
  for (double& x : sums) x = (s += rng.normal() + 0.3);
  const auto versions = second_difference_sums();
  ASSERT_GE(versions.size(), 1u);
  EXPECT_STREQ(versions.front().name, "portable");
  for (int64_t m : {1, 2, 3, 16, 100, 1000})
    for (int64_t from : {0, 1, 7, 17})
      for (int64_t length : {0, 1, 15, 16, 17, 33, 2500}) {
        const int64_t to = std::min<int64_t>(from + length, 5000 - 2 * m);
        if (to < from) continue;
        const double portable = versions.front().sum(sums.data(), m, from, to);
        double direct = 0;
        for (int64_t k = from; k < to; ++k) {
          const double d = sums[k + 2 * m] - 2 * sums[k + m] + sums[k];
          direct += d * d;
        }
        EXPECT_NEAR(portable, direct, 1e-12 * direct) << m << " " << from << " " << length;
        for (const auto& version : versions)
          EXPECT_EQ(version.sum(sums.data(), m, from, to), portable)
              << version.name << " m " << m << " from " << from << " length " << length;
      }
}

TEST(Allan, ClusterSizes) {
  EXPECT_EQ(cluster_sizes(100, TauSpacing::kOctave), (std::vector<int64_t>{1, 2, 4, 8, 16, 32}));
  EXPECT_EQ(cluster_sizes(250, TauSpacing::kDecade),
            (std::vector<int64_t>{1, 2, 5, 10, 20, 50, 100}));
  EXPECT_EQ(cluster_sizes(9, TauSpacing::kAll), (std::vector<int64_t>{1, 2, 3, 4}));
}

TEST(Allan, WhiteFmEdfFollowsSp1065AtEveryTau) {
  // SP 1065 Table 5, white FM, N = 1000 frequency points (1001 phase points): the edf at each
  // octave, down to the longest tau where only a few averages remain.
  const std::pair<double, double> table[] = {{1, 665.78},  {2, 569.91},  {4, 345.97},
                                             {8, 181.95},  {16, 91.31},  {32, 44.82},
                                             {64, 21.435}, {128, 9.722}, {256, 3.863}};
  for (const auto& [m, edf] : table)
    EXPECT_NEAR(overlapping_allan_edf(1001, m, -1), edf, 0.005 * edf) << "m = " << m;
}

TEST(Allan, LongTauIntervalsOnWhiteFmAreAsWideAsTheirEdf) {
  // The NIST data set is white FM: at m = 128 the edf is about 10, so the 68 % interval's
  // upper bound is about 1.6 times its lower one. A noise type misread from two noisy
  // neighbours (white PM's edf is ~400 there) would make it a fifth as wide.
  const auto y = nist_1000_point();
  auto curve = overlapping_allan_deviation(y, 1.0, cluster_sizes(1000, TauSpacing::kOctave));
  const AllanPoint& p = curve[7];
  ASSERT_EQ(p.m, 128);
  EXPECT_NEAR(p.edf, 9.722, 0.5);
  EXPECT_NEAR(p.ci_high / p.ci_low, 1.6, 0.1);
}

}  // namespace
}  // namespace gyrocal
