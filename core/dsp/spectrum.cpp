#include "core/dsp/spectrum.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/base/text.hpp"
#include "core/base/units.hpp"

namespace gyrocal {

namespace {
// A capture holds a little less than its plan's duration at its rate (its first samples set
// the time base, a dropped packet takes a few): the segments are sized to this share of it, so
// that a capture one sample short still completes its first segment.
constexpr double kCaptureShare = 0.9;

// The longest of 2^k and 3·2^k samples (lengths FFTW transforms fast) that `available` samples
// hold at kCaptureShare, up to the first covering `cover` samples, at least 64.
size_t segment_length(double available, double cover) {
  const auto fits = [&](size_t n) { return static_cast<double>(n) <= kCaptureShare * available; };
  size_t length = 64;
  for (size_t power = 64; static_cast<double>(length) < cover; power *= 2) {
    if (fits(power * 3 / 2)) length = power * 3 / 2;
    if (static_cast<double>(length) >= cover || !fits(power * 2)) break;
    length = power * 2;
  }
  return length;
}
}  // namespace

WelchBand::WelchBand(double rate_hz, size_t length)
    : rate_hz_(rate_hz), length_(length), ring_(length), fft_(length) {
  window_.resize(length_);
  for (size_t i = 0; i < length_; ++i) {
    window_[i] = 0.5 - 0.5 * std::cos(2 * std::numbers::pi * static_cast<double>(i) /
                                      static_cast<double>(length_));
    window_power_ += window_[i] * window_[i];
  }
  for (auto& p : psd_) p.assign(length_ / 2 + 1, 0.0);
}

// The spectrum serves the line check: a line stands 20 times above the median floor, and the
// floor of K averaged segments scatters by 1/√K. Half-overlapping segments make the most of a
// short capture; past 16 of them adjacent segments suffice, and past 32 (a floor scattering by
// under 18 %) one segment-length in four is analysed: a line that lasts through the capture
// keeps its strength, and an hour costs 80 FFTs per axis and band (438 if all overlapped).
size_t WelchBand::hop_after(int segments) const {
  return segments < 16 ? length_ / 2 : segments < 32 ? length_ : 4 * length_;
}

void WelchBand::add(const Eigen::Vector3d& x) {
  ring_[head_] = x;
  head_ = head_ + 1 == length_ ? 0 : head_ + 1;
  if (filled_ < length_) ++filled_;
  ++since_segment_;
  if (filled_ == length_ && (segments_ == 0 || since_segment_ >= hop_after(segments_))) segment();
}

void WelchBand::segment() {
  since_segment_ = 0;
  const double n = static_cast<double>(length_);
  const double centre = (n - 1) / 2;
  const double slope_den = n * (n * n - 1) / 12;  // Σ (i − centre)²
  const double scale = 1.0 / (rate_hz_ * window_power_);
  const double weight = 1.0 / (segments_ + 1);  // of this segment in the running mean
  const std::span<double> work = fft_.input();
  for (int axis = 0; axis < 3; ++axis) {
    // The ring unrolled, oldest first; then its least-squares line removed in one more pass.
    double sum = 0, weighted = 0;
    for (size_t i = 0, k = head_; i < length_; ++i, k = k + 1 == length_ ? 0 : k + 1) {
      const double y = ring_[k][axis];
      work[i] = y;
      sum += y;
      weighted += (static_cast<double>(i) - centre) * y;
    }
    const double mean = sum / n, slope = weighted / slope_den;
    for (size_t i = 0; i < length_; ++i)
      work[i] = (work[i] - mean - slope * (static_cast<double>(i) - centre)) * window_[i];
    const std::span<const std::complex<double>> spectrum = fft_.transform();
    std::vector<double>& psd = psd_[axis];
    for (size_t k = 0; k < psd.size(); ++k) {
      const double one_sided = (k == 0 || k == length_ / 2) ? 1.0 : 2.0;
      const double re = spectrum[k].real(), im = spectrum[k].imag();
      const double p = one_sided * (re * re + im * im) * scale;
      psd[k] += (p - psd[k]) * weight;
    }
  }
  ++segments_;
}

namespace {
int decimation_for(double rate_hz) {
  return rate_hz <= WelchSpectrum::kLowBandMaxHz
             ? 1
             : static_cast<int>(std::ceil(rate_hz / WelchSpectrum::kLowBandMaxHz));
}

// A fifth of the decimated rate: where the CIC's aliases stay 48 dB down (decimator.hpp).
constexpr double kCrossoverOfLowRate = 0.2;
}  // namespace

WelchSpectrum::WelchSpectrum(double rate_hz, double expected_duration_s)
    : low_(rate_hz / decimation_for(rate_hz),
           segment_length(std::max(64.0, expected_duration_s * rate_hz / decimation_for(rate_hz)),
                          10.0 * rate_hz / decimation_for(rate_hz))) {
  const int factor = decimation_for(rate_hz);
  const double low_rate_hz = low_.rate_hz();
  crossover_hz_ = rate_hz / 2;
  low_top_ = low_.length() / 2;
  if (factor > 1) {
    decimator_.emplace(factor);
    crossover_hz_ = kCrossoverOfLowRate * low_rate_hz;
    low_top_ = static_cast<size_t>(std::floor(crossover_hz_ / low_.bin_hz()));
    // Bins of at most a third of the crossover, so that the lowest line the high band shows is
    // resolved: 512 samples up to 17 kHz, 1024 up to 35 kHz.
    size_t length = 512;
    while (static_cast<double>(length) < 3 * rate_hz / crossover_hz_) length *= 2;
    length = std::min(length, segment_length(std::max(64.0, expected_duration_s * rate_hz),
                                             static_cast<double>(length)));
    high_.emplace(rate_hz, length);
    high_first_ = static_cast<size_t>(std::floor(crossover_hz_ / high_->bin_hz())) + 1;
  }
  droop_.resize(std::min(low_top_ + 3, low_.length() / 2 + 1));
  for (size_t k = 0; k < droop_.size(); ++k) {
    const double h =
        decimator_ ? decimator_->response(static_cast<double>(k) * low_.bin_hz() / rate_hz) : 1.0;
    droop_[k] = 1.0 / (h * h);
  }
  for (size_t k = 0; k <= low_top_; ++k)
    frequencies_hz_.push_back(static_cast<double>(k) * low_.bin_hz());
  if (high_)
    for (size_t k = high_first_; k <= high_->length() / 2; ++k)
      frequencies_hz_.push_back(static_cast<double>(k) * high_->bin_hz());
}

void WelchSpectrum::add(const Eigen::Vector3d& g) {
  if (!decimator_) {
    low_.add(g);
    return;
  }
  high_->add(g);
  if (const auto decimated = decimator_->add(g)) low_.add(*decimated);
}

double WelchSpectrum::low_psd(int axis, size_t k) const {
  return low_.psd(axis)[k] * droop_[k];
}

std::vector<double> WelchSpectrum::psd(int axis) const {
  std::vector<double> out;
  out.reserve(frequencies_hz_.size());
  for (size_t k = 0; k <= low_top_; ++k) out.push_back(low_psd(axis, k));
  if (high_)
    for (size_t k = high_first_; k <= high_->length() / 2; ++k) out.push_back(high_->psd(axis)[k]);
  return out;
}

std::vector<double> WelchSpectrum::asd(int axis) const {
  std::vector<double> out = psd(axis);
  for (double& v : out) v = std::sqrt(std::max(0.0, v));
  return out;
}

namespace {
// The lines of one band and axis whose peaks lie in bins [from, to] of `p`, against the median
// of those bins; `p` reaches at least two bins beyond `to` where it can.
std::vector<SpectralLine> band_lines(const std::vector<double>& p, double df, size_t from,
                                     size_t to, int axis) {
  std::vector<SpectralLine> out;
  to = std::min(to, p.size() - 2);
  if (from < 2 || from > to) return out;
  std::vector<double> sorted(p.begin() + static_cast<long>(from),
                             p.begin() + static_cast<long>(to) + 1);
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2),
                   sorted.end());
  const double floor = sorted[sorted.size() / 2];
  for (size_t k = from; k <= to; ++k) {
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
    out.push_back(line);
  }
  return out;
}
}  // namespace

std::string kind_name(const SpectralLine& line) {
  switch (line.kind) {
    case LineKind::kLine:
      return "line";
    case LineKind::kPlatter:
      return "platter";
    case LineKind::kPlatterHarmonic:
      break;
  }
  return strf("platter harmonic %d", line.harmonic);
}

bool set_kind_from_name(SpectralLine& line, std::string_view name) {
  constexpr std::string_view kHarmonic = "platter harmonic ";
  line.harmonic = 0;
  if (name == "line") {
    line.kind = LineKind::kLine;
  } else if (name == "platter") {
    line.kind = LineKind::kPlatter;
  } else if (name.size() == kHarmonic.size() + 1 && name.starts_with(kHarmonic) &&
             name.back() >= '2' && name.back() <= '8') {
    line.kind = LineKind::kPlatterHarmonic;
    line.harmonic = name.back() - '0';
  } else {
    return false;
  }
  return true;
}

std::vector<SpectralLine> WelchSpectrum::lines(double rotation_hz) const {
  std::vector<SpectralLine> out;
  if (segments() == 0) return out;
  for (int axis = 0; axis < 3; ++axis) {
    std::vector<double> low(droop_.size());
    for (size_t k = 0; k < low.size(); ++k) low[k] = low_psd(axis, k);
    const std::vector<SpectralLine> low_lines = band_lines(low, low_.bin_hz(), 2, low_top_, axis);
    out.insert(out.end(), low_lines.begin(), low_lines.end());
    if (!high_ || high_->segments() == 0) continue;
    // A line right at the crossover can peak in both bands' bins: it is the low band's.
    for (const SpectralLine& line :
         band_lines(high_->psd(axis), high_->bin_hz(), high_first_, high_->length() / 2, axis)) {
      const bool seen = std::any_of(low_lines.begin(), low_lines.end(), [&](const auto& l) {
        return std::abs(l.hz - line.hz) <= 2 * high_->bin_hz();
      });
      if (!seen) out.push_back(line);
    }
  }
  const double df = low_.bin_hz();
  for (SpectralLine& line : out) {
    if (rotation_hz <= 0) continue;
    const double harmonic = std::round(line.hz / rotation_hz);
    if (harmonic >= 1 && harmonic <= 8 && std::abs(line.hz - harmonic * rotation_hz) <= df) {
      line.kind = harmonic == 1 ? LineKind::kPlatter : LineKind::kPlatterHarmonic;
      line.harmonic = harmonic == 1 ? 0 : static_cast<int>(harmonic);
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
      strf("a %.2f Hz (%.1f rpm) %s of %.2f °/s on %s", top.hz, top.hz * kRpmPerHz,
           kind_name(top).c_str(), top.amplitude_dps, axis);
  if (top.amplitude_dps > t.oscillation_fail_dps) {
    r.status = CheckStatus::kFail;
    r.reason = what +
               ": too strong to average away — find the source (motor, belt, loose cube) and redo "
               "the step";
  } else if (top.amplitude_dps > t.oscillation_warn_dps) {
    r.status = CheckStatus::kWarn;
    r.reason =
        what +
        (top.kind == LineKind::kLine ? ": not the platter's rotation — a motor ripple?" : "");
  } else {
    r.status = CheckStatus::kPass;
    r.reason = what + ", below the warning level";
  }
  return r;
}

}  // namespace gyrocal
