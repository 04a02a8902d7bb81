#include "core/dsp/real_fft.hpp"

#include <fftw3.h>

#include <mutex>
#include <new>
#include <utility>

namespace gyrocal {

namespace {
void make_planner_thread_safe() {
  static std::once_flag once;
  std::call_once(once, [] { fftw_make_planner_thread_safe(); });
}
}  // namespace

RealFft::RealFft(size_t length) : length_(length) {
  make_planner_thread_safe();
  in_ = fftw_alloc_real(length_);
  // std::complex<double> and fftw_complex share their layout (FFTW manual, 4.1.1).
  out_ = reinterpret_cast<std::complex<double>*>(fftw_alloc_complex(length_ / 2 + 1));
  if (!in_ || !out_) {
    release();
    throw std::bad_alloc();
  }
  plan_ = fftw_plan_dft_r2c_1d(static_cast<int>(length_), in_,
                               reinterpret_cast<fftw_complex*>(out_), FFTW_ESTIMATE);
  if (!plan_) {
    release();
    throw std::bad_alloc();
  }
}

RealFft::RealFft(RealFft&& other) noexcept
    : length_(std::exchange(other.length_, 0)),
      in_(std::exchange(other.in_, nullptr)),
      out_(std::exchange(other.out_, nullptr)),
      plan_(std::exchange(other.plan_, nullptr)) {}

RealFft& RealFft::operator=(RealFft&& other) noexcept {
  if (this != &other) {
    release();
    length_ = std::exchange(other.length_, 0);
    in_ = std::exchange(other.in_, nullptr);
    out_ = std::exchange(other.out_, nullptr);
    plan_ = std::exchange(other.plan_, nullptr);
  }
  return *this;
}

RealFft::~RealFft() {
  release();
}

void RealFft::release() {
  if (plan_) fftw_destroy_plan(static_cast<fftw_plan>(plan_));
  fftw_free(in_);
  fftw_free(out_);
  plan_ = nullptr;
  in_ = nullptr;
  out_ = nullptr;
}

std::span<const std::complex<double>> RealFft::transform() {
  fftw_execute(static_cast<fftw_plan>(plan_));
  return {out_, length_ / 2 + 1};
}

}  // namespace gyrocal
