// Spectral oscillations: a streaming Welch power spectral density per axis and the lines that
// stand above its noise floor, at a cost per sample that does not grow with the sample rate.
//
// Two bands. The low band resolves what turns with the platter: segments of L samples (the
// longest of 2^k and 3·2^k that nine tenths of the planned capture hold, up to the first
// covering 10 s, so that a 45 rpm motor line at 0.75 Hz stands apart from a 33.3 rpm platter
// at 0.56 Hz, and a 20 s step at 104 Hz has its segment) of the stream decimated by
// D = ⌈f_s / 512 Hz⌉ (decimator.hpp: a fourth-order CIC, its passband droop divided out), so
// that the segments hold the same few thousand samples at 500 Hz or 32 kHz. Above 512 Hz the
// low band stops at a crossover of a fifth of its rate (CIC aliases at least 48 dB down) and
// the high band, the raw stream in segments of 512 samples up to 17 kHz, 1024 up to 35 kHz
// (bins of at most a third of the crossover), covers the rest up to f_s/2: a vibration at
// kilohertz is seen at its own frequency. At 512 Hz and below, the low band alone covers
// everything.
//
// Each band: 50 % overlap, each segment detrended (least-squares line) and Hann-windowed (past
// 16 segments they no longer overlap, past 32 one segment-length in four is analysed: long
// captures cost less); the one-sided PSD P_k = 2|X_k|²/(f_s·Σw²) is averaged over segments
// (FFTW, real-input, planned once). A line is a local maximum more than 20× its band's median
// floor; its amplitude is that of the sinusoid with the same power, A = sqrt(2·Σ P·Δf) over
// the peak's bins. Lines at the platter's rotation frequency and its harmonics are named as
// such; any other line (a motor ripple, a fan, a loose cube) is the operator's to hunt down.
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/base/check.hpp"
#include "core/dsp/decimator.hpp"
#include "core/dsp/real_fft.hpp"
#include "core/model/plan.hpp"

namespace gyrocal {

// What a line is: the platter's rotation, one of its harmonics (2 to 8), or anything else (a
// motor's ripple, a vibration).
enum class LineKind { kLine, kPlatter, kPlatterHarmonic };

struct SpectralLine {
  int axis = 0;
  double hz = 0;
  double amplitude_dps = 0;
  LineKind kind = LineKind::kLine;
  int harmonic = 0;  // kPlatterHarmonic: which, 2 to 8
};

// "line", "platter", "platter harmonic N": the name in messages, plots and session.json.
std::string kind_name(const SpectralLine& line);
// Sets `line`'s kind from its name; false for any other text.
bool set_kind_from_name(SpectralLine& line, std::string_view name);

// One Welch estimate of a three-axis stream at one rate, in segments of `length` samples.
class WelchBand {
 public:
  WelchBand(double rate_hz, size_t length);
  void add(const Eigen::Vector3d& x);
  int segments() const { return segments_; }
  double rate_hz() const { return rate_hz_; }
  size_t length() const { return length_; }
  double bin_hz() const { return rate_hz_ / static_cast<double>(length_); }
  // Bins 0 … length/2, (unit)²/Hz; zero until the first segment.
  const std::vector<double>& psd(int axis) const { return psd_[axis]; }

 private:
  void segment();
  size_t hop_after(int segments) const;  // samples from one segment's start to the next

  double rate_hz_;
  size_t length_;
  std::vector<double> window_;
  double window_power_ = 0;
  std::vector<Eigen::Vector3d> ring_;
  RealFft fft_;
  size_t filled_ = 0, since_segment_ = 0, head_ = 0;
  int segments_ = 0;
  std::array<std::vector<double>, 3> psd_;
};

class WelchSpectrum {
 public:
  static constexpr double kLowBandMaxHz = 512;
  // No IMU samples faster: a rate beyond it is a time column in the wrong unit, and the
  // decimator's taps grow with the square of the rate.
  static constexpr double kMaxRateHz = 1e6;

  WelchSpectrum(double rate_hz, double expected_duration_s);
  void add(const Eigen::Vector3d& gyro_dps);
  // The low band's segments (the platter's resolution): no line is judged before the first.
  int segments() const { return low_.segments(); }
  // Where the low band hands over to the high band (f_s/2 when there is no high band).
  double crossover_hz() const { return crossover_hz_; }
  // The estimate on one frequency axis, from 0 Hz: the low band's bins up to the crossover,
  // then the high band's above it; psd(axis) in (°/s)²/Hz at those frequencies.
  const std::vector<double>& frequencies_hz() const { return frequencies_hz_; }
  std::vector<double> psd(int axis) const;
  // The amplitude spectral density at the same frequencies, √psd in °/s/√Hz: what plots show.
  std::vector<double> asd(int axis) const;
  // Lines above the floor; `rotation_hz` names the platter's (0 when still).
  std::vector<SpectralLine> lines(double rotation_hz) const;

 private:
  // The low band's PSD with the decimator's droop divided out, bins 0 … low_top_.
  double low_psd(int axis, size_t k) const;

  std::optional<Decimator> decimator_;  // none at 512 Hz and below
  WelchBand low_;
  std::optional<WelchBand> high_;
  double crossover_hz_;
  size_t low_top_ = 0;         // the low band's last bin shown
  size_t high_first_ = 0;      // the high band's first bin shown
  std::vector<double> droop_;  // 1/|H|² of the decimator at the low band's bins
  std::vector<double> frequencies_hz_;
};

CheckResult oscillation_check(const std::vector<SpectralLine>& lines,
                              const CheckThresholds& thresholds, int segments);

}  // namespace gyrocal
