#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "core/checks/capture_stats.hpp"

namespace gyrocal {
namespace {

Sample at(double t, double x, double y = 0, double z = 0) {
  Sample s;
  s.t_s = t;
  s.gyro_dps = {x, y, z};
  return s;
}

TEST(CaptureStats, WhiteNoiseGivesTheTextbookStandardError) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0, 0.2);
  CaptureStats stats({50});
  const int n = 100000;
  for (int i = 0; i < n; ++i)
    stats.add(at(i / 50.0, 200 + noise(rng), noise(rng), -5 + noise(rng)));
  const CaptureSummary s = stats.summary();
  EXPECT_EQ(s.n, n);
  EXPECT_NEAR(s.mean_dps.x(), 200, 0.005);
  EXPECT_NEAR(s.std_dps.y(), 0.2, 0.003);
  // No correlation: the plateau is the samples themselves, σ/√n.
  EXPECT_NEAR(s.sem_dps.z(), 0.2 / std::sqrt(n), 0.02 * 0.2 / std::sqrt(n));
  EXPECT_NEAR(s.rate_hz, 50, 1e-9);
  EXPECT_EQ(s.gaps, 0);
}

// The coverage of mean ± 1.96 SEM and the RMS of (mean − truth)/SEM over repeated captures of
// `generate`'s noise (zero mean).
struct SemCalibration {
  double coverage = 0, rms_z = 0, sem2_over_scatter2 = 0;
};
template <class Generate>
SemCalibration calibrate_sem(int runs, int n, uint64_t seed, Generate generate) {
  std::mt19937_64 rng(seed);
  int covered = 0;
  double z2 = 0, sem2 = 0, scatter2 = 0;
  for (int r = 0; r < runs; ++r) {
    CaptureStats stats({100});
    auto next = generate(rng);
    for (int i = 0; i < n; ++i) stats.add(at(i / 100.0, next()));
    const CaptureSummary s = stats.summary();
    const double z = s.mean_dps.x() / s.sem_dps.x();
    covered += std::abs(z) < 1.96;
    z2 += z * z;
    sem2 += s.sem_dps.x() * s.sem_dps.x();
    scatter2 += s.mean_dps.x() * s.mean_dps.x();
  }
  return {static_cast<double>(covered) / runs, std::sqrt(z2 / runs), sem2 / scatter2};
}

TEST(CaptureStats, StandardErrorIsCalibratedOnWhiteNoise) {
  const SemCalibration c = calibrate_sem(600, 2000, 21, [](std::mt19937_64& rng) {
    return
        [&rng, noise = std::normal_distribution<double>(0, 0.3)]() mutable { return noise(rng); };
  });
  EXPECT_NEAR(c.coverage, 0.95, 0.03);
  EXPECT_GT(c.rms_z, 0.85);
  EXPECT_LT(c.rms_z, 1.15);
  // Unbiased, not a tenth high: the mean SEM² matches the scatter of the means.
  EXPECT_NEAR(c.sem2_over_scatter2, 1.0, 0.12);
}

TEST(CaptureStats, StandardErrorIsCalibratedOnAutoregressiveNoise) {
  // AR(1) with ρ = 0.9 (a correlation time of ten samples): 1/√n would be 4.4 times too small.
  const SemCalibration c = calibrate_sem(600, 4000, 22, [](std::mt19937_64& rng) {
    const double rho = 0.9;
    std::normal_distribution<double> noise;
    double x = noise(rng) / std::sqrt(1 - rho * rho);
    return [&rng, noise, x, rho]() mutable { return x = rho * x + noise(rng); };
  });
  EXPECT_NEAR(c.coverage, 0.95, 0.03);
  EXPECT_GT(c.rms_z, 0.85);
  EXPECT_LT(c.rms_z, 1.15);
  EXPECT_NEAR(c.sem2_over_scatter2, 1.0, 0.15);
}

TEST(CaptureStats, PlateauIsTheSamplesForWhiteNoiseAndCoarserForCorrelated) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise;
  BlockingSem white, correlated;
  double x = 0;
  for (int i = 0; i < 20000; ++i) {
    white.add(noise(rng));
    correlated.add(x = 0.95 * x + noise(rng));
  }
  EXPECT_EQ(white.plateau_level(), 0);
  ASSERT_TRUE(correlated.plateau_level().has_value());
  EXPECT_GE(*correlated.plateau_level(), 4);  // blocks of 16 or more samples
}

TEST(CaptureStats, CorrelatedNoiseIsNotMistakenForIndependent) {
  // AR(1) with ρ = 0.98: the mean's true standard error is √((1+ρ)/(1−ρ)) ≈ 9.95 × σ/√n.
  // Over many repetitions the reported SEM must cover the actual scatter of the means.
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise;
  const double rho = 0.98;
  const int n = 4000, runs = 200;
  double scatter2 = 0, reported2 = 0;
  for (int r = 0; r < runs; ++r) {
    CaptureStats stats({50});
    double x = noise(rng) / std::sqrt(1 - rho * rho);
    for (int i = 0; i < n; ++i) {
      x = rho * x + noise(rng);
      stats.add(at(i / 50.0, x));
    }
    const auto s = stats.summary();
    scatter2 += s.mean_dps.x() * s.mean_dps.x();
    reported2 += s.sem_dps.x() * s.sem_dps.x();
  }
  const double ratio = std::sqrt(reported2 / scatter2);
  EXPECT_GT(ratio, 0.85);
  EXPECT_LT(ratio, 1.2);
}

TEST(CaptureStats, SpeedRippleDoesNotShrinkTheStandardError) {
  // A 0.75 Hz ripple of 0.4 °/s over 20 s at 50 Hz, random phase, little white noise: the
  // reported SEM must not be smaller than the scatter of the mean over phases.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> phase(0, 2 * std::numbers::pi);
  std::normal_distribution<double> noise(0, 0.02);
  double scatter2 = 0, min_sem = 1e9;
  const int runs = 200;
  for (int r = 0; r < runs; ++r) {
    CaptureStats stats({50});
    const double p = phase(rng);
    for (int i = 0; i < 1000; ++i) {
      const double t = i / 50.0;
      stats.add(at(t, 0.4 * std::sin(2 * std::numbers::pi * 0.75 * t + p) + noise(rng)));
    }
    const auto s = stats.summary();
    scatter2 += s.mean_dps.x() * s.mean_dps.x();
    min_sem = std::min(min_sem, s.sem_dps.x());
  }
  EXPECT_GT(min_sem, std::sqrt(scatter2 / runs));
}

TEST(CaptureStats, ALineRemovedLeavesTheConstantRateWithTheNoiseOwnStandardError) {
  // The ripple of the test above on 0.2 °/s of white noise, over 19.5 s: not a whole number
  // of its periods, so a plain mean keeps up to A/(ωT) = 0.0044 °/s of it. With the line
  // regressed out at the spectrum's estimate of its frequency (0.2 % off, refined on the
  // series), the mean less the leak is the constant rate, covered by the line-free SEM as
  // white noise would be. Blocking alone cannot see past the sinusoid.
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> phase(0, 2 * std::numbers::pi);
  std::normal_distribution<double> noise(0, 0.2);
  const int runs = 400, n = 975;
  const double hz = 0.75, w = 2 * std::numbers::pi * hz;
  int covered = 0;
  double z2 = 0, plain_z2 = 0, sem_sum = 0;
  const double line_hz[] = {0.7516};
  for (int r = 0; r < runs; ++r) {
    CaptureStats stats({50});
    const double p = phase(rng);
    for (int i = 0; i < n; ++i)
      stats.add(at(i / 50.0, 0.4 * std::sin(w * i / 50.0 + p) + noise(rng)));
    const LineFreeMean line_free = stats.without_lines(line_hz);
    ASSERT_EQ(line_free.line_hz.size(), 1u);
    EXPECT_NEAR(line_free.line_hz[0], hz, 0.002);
    const double sem = line_free.sem_dps.x();
    const double plain = stats.summary().mean_dps.x();
    const double z = (plain - line_free.leak_dps.x()) / sem;
    covered += std::abs(z) < 1.96;
    z2 += z * z;
    plain_z2 += plain * plain / (sem * sem);
    sem_sum += sem;
    if (r == 0) {
      EXPECT_GT(stats.summary().sem_dps.x(), 2 * sem);  // blocking alone: its upper bound
    }
  }
  EXPECT_NEAR(sem_sum / runs, 0.2 / std::sqrt(n), 0.05 * 0.2 / std::sqrt(n));
  EXPECT_NEAR(static_cast<double>(covered) / runs, 0.95, 0.03);
  EXPECT_NEAR(std::sqrt(z2 / runs), 1.0, 0.1);
  // The plain mean, against the same SEM, is off by more than its noise: the leak matters.
  EXPECT_GT(std::sqrt(plain_z2 / runs), 1.15);
}

TEST(CaptureStats, ALineWhosePeriodTheBlocksDivideLeavesTheMeanAlone) {
  // 100 000 samples decimate to blocks of 16 at 100 Hz: a 6.25 Hz line is then constant
  // across blocks. Its column centres to nothing and is dropped; the constant is not.
  CaptureStats stats({100});
  for (int i = 0; i < 100000; ++i) stats.add(at(i / 100.0, 1.5 + ((i % 16) < 8 ? 0.3 : -0.3)));
  const double line_hz[] = {6.25};
  const LineFreeMean line_free = stats.without_lines(line_hz);
  EXPECT_TRUE(line_free.leak_dps.allFinite());
  EXPECT_NEAR(stats.summary().mean_dps.x() - line_free.leak_dps.x(), 1.5, 1e-6);
}

TEST(CaptureStats, LongCapturesAreDecimatedInBoundedMemory) {
  DecimatedSeries series;
  for (int i = 0; i < 100000; ++i) series.add(i * 0.01, Eigen::Vector3d::Constant(i % 2));
  EXPECT_LE(series.blocks().size(), DecimatedSeries::kMaxBlocks);
  EXPECT_EQ(series.samples_per_block(), 16);
  EXPECT_NEAR(series.blocks().front().gyro_dps.x(), 0.5, 1e-12);
  EXPECT_NEAR(series.blocks().front().t_s, 0.075, 1e-12);
}

TEST(CaptureStats, CountsMissingSamples) {
  CaptureStats stats({100});
  int64_t k = 0;
  for (int i = 0; i < 1000; ++i) {
    if (i == 300) k += 5;  // five samples lost
    if (i == 700) k += 1;  // one lost
    stats.add(at(static_cast<double>(k++) / 100.0, 0));
  }
  EXPECT_EQ(stats.summary().gaps, 6);
}

TEST(CaptureStats, EstimatesTheRateWhenNotDeclared) {
  CaptureStats stats;
  int64_t k = 0;
  for (int i = 0; i < 500; ++i) {
    if (i == 5 || i == 250) k += 2;
    stats.add(at(static_cast<double>(k++) / 200.0, 0));
  }
  EXPECT_EQ(stats.summary().gaps, 4);
}

TEST(CaptureStats, CountsSaturatedReadingsPerAxis) {
  CaptureOptions options;
  options.nominal_rate_hz = 50;
  options.full_scale_dps = 250;
  CaptureStats stats(options);
  for (int i = 0; i < 100; ++i) stats.add(at(i / 50.0, i < 10 ? 250 : 200, -250, 0));
  const auto s = stats.summary();
  EXPECT_EQ(s.saturated[0], 10);
  EXPECT_EQ(s.saturated[1], 100);
  EXPECT_EQ(s.saturated[2], 0);
}

TEST(CaptureStats, AveragesTemperatureAndGravityWhenPresent) {
  Channels ch;
  ch.accel = ch.temp = true;
  CaptureStats stats({50}, ch);
  for (int i = 0; i < 100; ++i) {
    Sample s = at(i / 50.0, 0);
    s.temp_c = 20 + i * 0.01;
    s.accel_g = {0, 0, 1};
    stats.add(s);
  }
  const auto s = stats.summary();
  ASSERT_TRUE(s.temp_mean_c && s.accel_mean_g);
  EXPECT_NEAR(*s.temp_mean_c, 20.495, 1e-9);
  EXPECT_NEAR(s.accel_mean_g->z(), 1, 1e-12);
  EXPECT_FALSE(CaptureStats().summary().temp_mean_c);
}

TEST(CaptureStats, WholePeriodsOfALineLeaveItOutOfTheMean) {
  CaptureStats stats({50, 2000, true});
  // 5 °/s and a 1 °/s, 0.75 Hz line over 7.3 s: 5.475 periods, so the plain mean keeps a part.
  for (int i = 0; i < 365; ++i) {
    const double t = i / 50.0;
    stats.add(at(t, 5 + std::sin(2 * std::numbers::pi * 0.75 * t + 0.3)));
  }
  const auto plain = stats.summary();
  const auto trimmed = stats.summary_over_whole_periods(1 / 0.75);
  ASSERT_TRUE(trimmed);
  EXPECT_GT(std::abs(plain.mean_dps.x() - 5), 0.02);
  EXPECT_LT(std::abs(trimmed->mean_dps.x() - 5), 0.005);
  EXPECT_NEAR(*trimmed->trimmed_to_s, 5 / 0.75, 1e-9);
  EXPECT_FALSE(stats.summary_over_whole_periods(20));  // longer than the tail kept
}

}  // namespace
}  // namespace gyrocal
