#include "core/spectrum.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <unsupported/Eigen/FFT>

#include "core/text.hpp"

namespace gyrocal {

WelchSpectrum::WelchSpectrum(double rate_hz, double expected_duration_s) : rate_hz_(rate_hz) {
  // The largest power of two the capture holds, up to the first one covering 10 s.
  const double available = std::max(64.0, expected_duration_s * rate_hz);
  size_t cap = 64;
  while (static_cast<double>(cap) < 10.0 * rate_hz) cap *= 2;
  length_ = 64;
  while (static_cast<double>(length_ * 2) <= available && length_ < cap) length_ *= 2;
  window_.resize(length_);
  for (size_t i = 0; i < length_; ++i) {
    window_[i] = 0.5 - 0.5 * std::cos(2 * std::numbers::pi * static_cast<double>(i) /
                                      static_cast<double>(length_));
    window_power_ += window_[i] * window_[i];
  }
  fft_.SetFlag(Eigen::FFT<double>::HalfSpectrum);  // bins 0..L/2: all a real signal has
  ring_.resize(length_);
  work_.resize(length_);
  for (auto& p : psd_) p.assign(length_ / 2 + 1, 0.0);
}

// The spectrum serves the line check: a line stands 20 times above the median floor, and the
// floor of K averaged segments scatters by 1/√K. Half-overlapping segments make the most of a
// short capture; past 16 of them adjacent segments suffice, and past 32 (a floor scattering by
// under 18 %) one segment-length in four is analysed: a line that lasts through the capture
// keeps its strength, and an hour at 1 kHz costs 80 FFTs per axis (438 if all overlapped).
size_t WelchSpectrum::hop_after(int segments) const {
  return segments < 16 ? length_ / 2 : segments < 32 ? length_ : 4 * length_;
}

void WelchSpectrum::add(const Eigen::Vector3d& g) {
  ring_[head_] = g;
  head_ = (head_ + 1) % length_;
  filled_ = std::min(filled_ + 1, length_);
  ++since_segment_;
  const size_t hop = hop_after(segments_);
  if (filled_ == length_ && (segments_ == 0 || since_segment_ >= hop)) segment();
}

void WelchSpectrum::segment() {
  since_segment_ = 0;
  const double n = static_cast<double>(length_);
  const double centre = (n - 1) / 2;
  const double slope_den = n * (n * n - 1) / 12;  // Σ (i − centre)²
  const double scale = 1.0 / (rate_hz_ * window_power_);
  const double weight = 1.0 / (segments_ + 1);  // of this segment in the running mean
  for (int axis = 0; axis < 3; ++axis) {
    // The ring unrolled, oldest first; then its least-squares line removed in one more pass.
    double sum = 0, weighted = 0;
    for (size_t i = 0, k = head_; i < length_; ++i, k = k + 1 == length_ ? 0 : k + 1) {
      const double y = ring_[k][axis];
      work_[i] = y;
      sum += y;
      weighted += (static_cast<double>(i) - centre) * y;
    }
    const double mean = sum / n, slope = weighted / slope_den;
    for (size_t i = 0; i < length_; ++i)
      work_[i] = (work_[i] - mean - slope * (static_cast<double>(i) - centre)) * window_[i];
    fft_.fwd(spectrum_, work_);
    std::vector<double>& psd = psd_[axis];
    for (size_t k = 0; k < psd.size(); ++k) {
      const double one_sided = (k == 0 || k == length_ / 2) ? 1.0 : 2.0;
      const double p = one_sided * std::norm(spectrum_[k]) * scale;
      psd[k] += (p - psd[k]) * weight;
    }
  }
  ++segments_;
}

std::vector<SpectralLine> WelchSpectrum::lines(double rotation_hz) const {
  std::vector<SpectralLine> out;
  if (segments_ == 0) return out;
  const double df = bin_hz();
  for (int axis = 0; axis < 3; ++axis) {
    const std::vector<double>& p = psd_[axis];
    std::vector<double> sorted(p.begin() + 2, p.end());
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2),
                     sorted.end());
    const double floor = sorted[sorted.size() / 2];
    for (size_t k = 2; k + 1 < p.size(); ++k) {
      if (!(p[k] > 20 * floor && p[k] >= p[k - 1] && p[k] > p[k + 1])) continue;
      // The Hann window spreads a line over about four bins: take its power from k−2..k+2.
      double power = 0;
      for (size_t j = k - 2; j <= std::min(k + 2, p.size() - 1); ++j)
        power += std::max(0.0, p[j] - floor) * df;
      SpectralLine line;
      line.axis = axis;
      // Peak frequency refined by the power-weighted centroid of the three central bins.
      const double w0 = p[k - 1], w1 = p[k], w2 = p[k + 1];
      line.hz = df * (static_cast<double>(k) + (w2 - w0) / (w0 + w1 + w2));
      line.amplitude_dps = std::sqrt(2 * power);
      line.kind = "line";
      if (rotation_hz > 0) {
        const double harmonic = std::round(line.hz / rotation_hz);
        if (harmonic >= 1 && harmonic <= 8 && std::abs(line.hz - harmonic * rotation_hz) <= df)
          line.kind =
              harmonic == 1 ? "platter" : strf("platter harmonic %d", static_cast<int>(harmonic));
      }
      out.push_back(line);
    }
  }
  std::sort(out.begin(), out.end(),
            [](const auto& a, const auto& b) { return a.amplitude_dps > b.amplitude_dps; });
  if (out.size() > 12) out.resize(12);
  return out;
}

CheckResult oscillation_check(const std::vector<SpectralLine>& lines, const CheckThresholds& t,
                              int segments) {
  CheckResult r;
  r.threshold = t.oscillation_fail_dps;
  if (segments == 0) {
    r.reason = "the capture is shorter than one spectral segment";
    return r;
  }
  if (lines.empty()) {
    r.status = CheckStatus::kPass;
    r.reason = "no spectral line above the noise floor";
    return r;
  }
  const SpectralLine& top = lines.front();
  r.value = top.amplitude_dps;
  const char* axis = top.axis == 0 ? "x" : top.axis == 1 ? "y" : "z";
  const std::string what =
      strf("a %.2f Hz (%.1f rpm) %s of %.2f °/s on %s", top.hz, top.hz * 60,
           top.kind == "line" ? "line" : top.kind.c_str(), top.amplitude_dps, axis);
  if (top.amplitude_dps > t.oscillation_fail_dps) {
    r.status = CheckStatus::kFail;
    r.reason = what +
               ": too strong to average away — find the source (motor, belt, loose cube) and redo "
               "the step";
  } else if (top.amplitude_dps > t.oscillation_warn_dps) {
    r.status = CheckStatus::kWarn;
    r.reason = what + (top.kind == "line" ? ": not the platter's rotation — a motor ripple?" : "");
  } else {
    r.status = CheckStatus::kPass;
    r.reason = what + ", below the warning level";
  }
  return r;
}

}  // namespace gyrocal
