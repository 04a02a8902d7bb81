// Spectral oscillations: a streaming Welch power spectral density per axis and the lines that
// stand above its noise floor.
//
// Segments of L samples (the largest power of two the capture holds, up to 10 s, so that a 45 rpm
// motor line at 0.75 Hz stands apart from a 33.3 rpm platter at 0.56 Hz), 50 % overlap, each
// detrended (least-squares line) and Hann-windowed (past 16 segments they no longer overlap,
// past 32 one segment-length in four is analysed: long captures cost less); the one-sided PSD
// P_k = 2|X_k|²/(f_s·Σw²) is averaged over segments. A line is a local maximum more than 20× the
// median floor; its amplitude is that of the sinusoid with the same power, A = sqrt(2·Σ P·Δf) over
// the peak's bins. Lines at the platter's rotation frequency and its harmonics are named as such;
// any other line (a motor ripple, a fan, a loose cube) is the operator's to hunt down.
#pragma once

#include <Eigen/Core>
#include <complex>
#include <unsupported/Eigen/FFT>
#include <vector>

#include "core/check.hpp"
#include "core/plan.hpp"
#include "core/sample.hpp"

namespace gyrocal {

struct SpectralLine {
  int axis = 0;
  double hz = 0;
  double amplitude_dps = 0;
  std::string kind;  // "platter", "platter harmonic N", "line"
};

class WelchSpectrum {
 public:
  WelchSpectrum(double rate_hz, double expected_duration_s);
  void add(const Eigen::Vector3d& gyro_dps);
  // Flushes nothing: segments are only whole ones. Empty until the first segment.
  int segments() const { return segments_; }
  double bin_hz() const { return rate_hz_ / static_cast<double>(length_); }
  const std::vector<double>& psd(int axis) const { return psd_[axis]; }
  // Lines above the floor; `rotation_hz` names the platter's (0 when still).
  std::vector<SpectralLine> lines(double rotation_hz) const;

 private:
  void segment();
  size_t hop_after(int segments) const;  // samples from one segment's start to the next

  double rate_hz_;
  size_t length_;
  std::vector<double> window_;
  double window_power_ = 0;
  std::vector<Eigen::Vector3d> ring_;
  std::vector<double> work_;  // one axis of a segment
  std::vector<std::complex<double>> spectrum_;
  Eigen::FFT<double> fft_;  // keeps its plan between segments
  size_t filled_ = 0, since_segment_ = 0, head_ = 0;
  int segments_ = 0;
  std::vector<double> psd_[3];
};

CheckResult oscillation_check(const std::vector<SpectralLine>& lines,
                              const CheckThresholds& thresholds, int segments);

}  // namespace gyrocal
