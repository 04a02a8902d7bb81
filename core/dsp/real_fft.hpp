// The discrete Fourier transform of a real sequence of fixed length, through FFTW3: planned
// once when made (FFTW_ESTIMATE, so the same length always takes the same arithmetic and
// results repeat bit for bit), then reused for every transform of that length.
//
//   X_k = Σ_{i<n} x_i · exp(−2πi·k·i/n),  k = 0 … n/2 (the rest mirror them for real x)
//
// FFTW's planner is process-wide state; it is made thread-safe before the first plan, so that
// spectra can be built on several threads at once (each object itself is used by one thread).
#pragma once

#include <complex>
#include <cstddef>
#include <span>

namespace gyrocal {

class RealFft {
 public:
  explicit RealFft(size_t length);
  RealFft(const RealFft&) = delete;
  RealFft& operator=(const RealFft&) = delete;
  RealFft(RealFft&& other) noexcept;
  RealFft& operator=(RealFft&& other) noexcept;
  ~RealFft();

  size_t length() const { return length_; }
  // The input to fill before transform(): `length` values, kept until overwritten.
  std::span<double> input() { return {in_, length_}; }
  // Transforms the input: bins 0 … length/2, valid until the next transform.
  std::span<const std::complex<double>> transform();

 private:
  void release();

  size_t length_ = 0;
  double* in_ = nullptr;
  std::complex<double>* out_ = nullptr;
  void* plan_ = nullptr;  // fftw_plan
};

}  // namespace gyrocal
