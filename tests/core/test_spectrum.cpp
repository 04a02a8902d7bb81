// The spectrum's parts against what they must be: FFTW's transform against the DFT's
// definition, the decimator against its stated response, and the two-band Welch estimate at
// every sample rate from 50 Hz to 32 kHz against lines and noise of known strength.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <numbers>

#include "core/base/random.hpp"
#include "core/dsp/decimator.hpp"
#include "core/dsp/real_fft.hpp"
#include "core/dsp/spectrum.hpp"

namespace gyrocal {
namespace {

constexpr double kTwoPi = 2 * std::numbers::pi;

TEST(RealFft, EqualsTheDefinitionOfTheDft) {
  for (const size_t n : {16u, 64u, 1024u}) {
    RealFft fft(n);
    Random rng(n);
    std::vector<double> x(n);
    for (size_t i = 0; i < n; ++i) x[i] = fft.input()[i] = rng.normal();
    const auto X = fft.transform();
    ASSERT_EQ(X.size(), n / 2 + 1);
    for (size_t k = 0; k <= n / 2; k += (n > 64 ? 37 : 1)) {
      std::complex<double> sum = 0;
      for (size_t i = 0; i < n; ++i)
        sum += x[i] *
               std::polar(1.0, -kTwoPi * static_cast<double>(k * i % n) / static_cast<double>(n));
      EXPECT_NEAR(std::abs(X[k] - sum), 0.0, 1e-10 * std::sqrt(static_cast<double>(n)))
          << n << " " << k;
    }
  }
}

TEST(RealFft, ReusesItsPlanAndCanBeMoved) {
  RealFft a(32);
  for (double& v : a.input()) v = 1;
  EXPECT_NEAR(a.transform()[0].real(), 32, 1e-12);
  RealFft b = std::move(a);
  for (double& v : b.input()) v = 2;
  EXPECT_NEAR(b.transform()[0].real(), 64, 1e-12);
  EXPECT_NEAR(std::abs(b.transform()[1]), 0, 1e-12);
}

// The amplitude of a sinusoid of `f_hz` through the decimator, from its outputs' projection.
double through(int factor, double rate_hz, double f_hz, int outputs) {
  Decimator d(factor);
  std::complex<double> sum = 0;
  int given = 0;
  for (int64_t n = 0; given < outputs; ++n) {
    const double t = static_cast<double>(n) / rate_hz;
    const auto y = d.add(Eigen::Vector3d(std::sin(kTwoPi * f_hz * t), 1, 0));
    if (!y) continue;
    EXPECT_NEAR((*y)[1], 1.0, 1e-12);  // unit gain at 0 Hz, from the very first output
    // Output m is centred N(D−1)/2 inputs before its last one: project on the input's phase.
    const double t_out = t - Decimator::kOrder * (factor - 1) / 2.0 / rate_hz;
    sum += (*y)[0] * std::polar(1.0, -kTwoPi * f_hz * t_out);
    ++given;
  }
  return 2 * std::abs(sum) / outputs;
}

TEST(Decimator, RespondsAsItsFormulaStates) {
  const int factor = 40;
  const double rate_hz = 20000, out_hz = rate_hz / factor;
  const Decimator d(factor);
  for (const double f : {3.0, 0.1 * out_hz, 0.2 * out_hz}) {
    const double amplitude = through(factor, rate_hz, f, 4000);
    EXPECT_NEAR(amplitude, d.response(f / rate_hz), 2e-3) << f;
  }
  // The droop the spectrum divides out is at most 24 % up to a fifth of the output rate.
  EXPECT_GT(d.response(0.2 * out_hz / rate_hz), 0.76);
  // An input within a fifth of the output rate of a multiple of it arrives 48 dB down relative
  // to where it lands.
  for (const int multiple : {1, 2, 7})
    for (const double offset : {-0.2, -0.05, 0.05, 0.2}) {
      const double f = (multiple + offset) * out_hz;
      EXPECT_LT(d.response(f / rate_hz) / d.response(std::abs(offset) * out_hz / rate_hz),
                std::pow(10, -48 / 20.0))
          << f;
    }
}

TEST(Decimator, GivesOneOutputPerFactorInputsOnceWhole) {
  for (const int factor : {2, 3, 40, 63}) {
    Decimator d(factor);
    int given = 0;
    const int inputs = 100 * factor;
    for (int n = 0; n < inputs; ++n) given += d.add(Eigen::Vector3d::Ones()).has_value();
    const int first_whole = (Decimator::kOrder * (factor - 1) + factor - 1) / factor;
    EXPECT_EQ(given, 100 - first_whole) << factor;
  }
}

struct Tone {
  int axis;
  double hz, amplitude_dps;
};

// `seconds` of white noise (σ per axis) plus the tones, through a spectrum at `rate_hz`.
WelchSpectrum spectrum_of(double rate_hz, double seconds, double sigma_dps,
                          const std::vector<Tone>& tones, uint64_t seed = 1) {
  WelchSpectrum w(rate_hz, seconds);
  Random rng(seed);
  const auto n = static_cast<int64_t>(seconds * rate_hz);
  for (int64_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) / rate_hz;
    Eigen::Vector3d g(rng.normal(), rng.normal(), rng.normal());
    g *= sigma_dps;
    g.z() -= 200;
    for (const Tone& tone : tones)
      g[tone.axis] += tone.amplitude_dps * std::sin(kTwoPi * tone.hz * t);
    w.add(g);
  }
  return w;
}

const SpectralLine* line_near(const std::vector<SpectralLine>& lines, int axis, double hz,
                              double within_hz) {
  for (const SpectralLine& l : lines)
    if (l.axis == axis && std::abs(l.hz - hz) <= within_hz) return &l;
  return nullptr;
}

class EveryRate : public ::testing::TestWithParam<double> {};

// The platter and a 45 rpm motor apart, a line in the low band's droop, a kilohertz vibration
// in the high band: each found at its frequency with its amplitude, at any rate.
TEST_P(EveryRate, FindsEachLineAtItsFrequencyAndStrength) {
  const double rate_hz = GetParam();
  const double nyquist = rate_hz / 2;
  std::vector<Tone> tones = {
      {0, 100.0 / 3 / 60, 1.0}, {1, 0.75, 0.8}, {2, std::min(40.0, 0.4 * nyquist), 0.6}};
  if (rate_hz > WelchSpectrum::kLowBandMaxHz) tones.push_back({0, 0.61 * nyquist, 1.5});
  const WelchSpectrum w = spectrum_of(rate_hz, 40, 0.3, tones);
  ASSERT_GT(w.segments(), 0);
  const auto lines = w.lines(100.0 / 3 / 60);
  for (const Tone& tone : tones) {
    const SpectralLine* l = line_near(lines, tone.axis, tone.hz, std::max(0.03, 0.01 * tone.hz));
    ASSERT_NE(l, nullptr) << rate_hz << " Hz: no line at " << tone.hz;
    EXPECT_NEAR(l->amplitude_dps, tone.amplitude_dps, 0.1 * tone.amplitude_dps)
        << rate_hz << " Hz, line at " << tone.hz;
  }
  EXPECT_EQ(line_near(lines, 0, 100.0 / 3 / 60, 0.03)->kind, LineKind::kPlatter);
  EXPECT_EQ(lines.size(), tones.size()) << "a spurious line";
}

// White noise of σ has the one-sided PSD 2σ²/f_s everywhere: both bands, the droop divided
// out, read the same level.
TEST_P(EveryRate, WhiteNoiseReadsItsLevelInBothBands) {
  const double rate_hz = GetParam();
  const double sigma = 0.5;
  const WelchSpectrum w = spectrum_of(rate_hz, 60, sigma, {});
  const double expected = 2 * sigma * sigma / rate_hz;
  const std::vector<double>& hz = w.frequencies_hz();
  for (int axis = 0; axis < 3; ++axis) {
    const std::vector<double> p = w.psd(axis);
    ASSERT_EQ(p.size(), hz.size());
    EXPECT_EQ(w.asd(axis)[p.size() / 2], std::sqrt(p[p.size() / 2]));
    double low = 0, high = 0;
    int n_low = 0, n_high = 0;
    for (size_t k = 2; k + 1 < p.size(); ++k) {
      if (hz[k] <= w.crossover_hz()) {
        low += p[k];
        ++n_low;
      } else {
        high += p[k];
        ++n_high;
      }
    }
    EXPECT_NEAR(low / n_low / expected, 1.0, 0.05) << rate_hz << " Hz, axis " << axis;
    if (n_high) {
      EXPECT_NEAR(high / n_high / expected, 1.0, 0.05) << rate_hz << " Hz, axis " << axis;
    }
  }
  EXPECT_TRUE(w.lines(0).empty());
}

// What makes the cost per sample independent of the rate: the frequency axis, and the
// segments behind it, stay the same few thousand bins from 50 Hz to 32 kHz.
TEST_P(EveryRate, TheSpectrumsSizeDoesNotGrowWithTheRate) {
  const double rate_hz = GetParam();
  const WelchSpectrum w(rate_hz, 3600);
  EXPECT_LT(w.frequencies_hz().size(), 4700u) << rate_hz;
  EXPECT_NEAR(w.frequencies_hz().back(), rate_hz / 2 * (1 - 2.0 / 8192), rate_hz / 2 * 0.01);
  // The platter and the 45 rpm motor are bins apart.
  EXPECT_LT(w.frequencies_hz()[1], 0.1);
}

INSTANTIATE_TEST_SUITE_P(Rates, EveryRate,
                         ::testing::Values(50.0, 400.0, 1000.0, 1666.0, 6664.0, 20000.0, 32000.0),
                         [](const auto& info) {
                           return std::to_string(static_cast<int>(info.param)) + "Hz";
                         });

// A step planned for 20 s holds a little less (2 028 samples at 104 Hz, not 2 080): its segment
// still completes, at every output rate a consumer IMU offers, and the 45 rpm motor's line
// stands apart from the platter's.
TEST(WelchSpectrum, AStepALittleShortOfItsPlanStillHasItsSegment) {
  for (const double rate_hz : {50.0, 100.0, 104.0, 200.0, 208.0, 400.0, 416.0, 833.0}) {
    WelchSpectrum w(rate_hz, 20);
    Random rng(3);
    const auto n = static_cast<int64_t>(19.5 * rate_hz);
    for (int64_t i = 0; i < n; ++i) {
      const double t = static_cast<double>(i) / rate_hz;
      Eigen::Vector3d g(rng.normal(), rng.normal(), rng.normal());
      g *= 0.05;
      g.z() += -200 + 0.4 * std::sin(kTwoPi * 0.75 * t);
      g.x() += 0.3 * std::sin(kTwoPi * 100.0 / 3 / 60 * t);
      w.add(g);
    }
    ASSERT_GT(w.segments(), 0) << rate_hz << " Hz";
    const auto lines = w.lines(100.0 / 3 / 60);
    EXPECT_NE(line_near(lines, 2, 0.75, 0.05), nullptr) << rate_hz << " Hz: no motor line";
    EXPECT_NE(line_near(lines, 0, 100.0 / 3 / 60, 0.05), nullptr) << rate_hz << " Hz: no platter";
  }
}

// A strong vibration where the decimator suppresses its alias least (a fifth of the low band's
// rate from its rate) leaves no line in the low band worth a warning.
TEST(WelchSpectrum, AStrongVibrationLeavesNoAliasWorthAWarning) {
  const double rate_hz = 20000, low_hz = rate_hz / 40;
  const double vibration_hz = low_hz - 0.19 * low_hz;  // aliases to 0.19·low_hz = 95 Hz
  const WelchSpectrum w = spectrum_of(rate_hz, 30, 0.3, {{0, vibration_hz, 50.0}});
  const auto lines = w.lines(0);
  const SpectralLine* real = line_near(lines, 0, vibration_hz, 20);
  ASSERT_NE(real, nullptr);
  EXPECT_NEAR(real->amplitude_dps, 50, 5);
  for (const SpectralLine& l : lines) {
    if (l.hz < w.crossover_hz()) {
      EXPECT_LT(l.amplitude_dps, 0.25) << l.hz << " Hz";
    }
  }
}

}  // namespace
}  // namespace gyrocal
