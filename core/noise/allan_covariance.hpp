// The covariance of a record's overlapping Allan variance estimates at several cluster sizes,
// for a record of the IEEE Std 952 noise model: what the noise terms' standard errors need
// (core/noise/noise_terms.hpp), computed rather than bootstrapped.
//
// With the running sums S_k (core/noise/allan.hpp), a point's estimate is
// σ̂²(m) = Σ_k Δ_k² / (2m²n), Δ_k = S_{k+2m} − 2S_{k+m} + S_k, n of them. For Gaussian noise
// Cov(Δ_k², Δ'_l²) = 2·Cov(Δ_k, Δ'_l)², and Cov(Δ_k, Δ'_l) = R(k − l) = Σ_pq a_p b_q G(k − l + p −
// q) over the two second differences' taps (1, −2, 1 at 0, m, 2m), where G is the sums' generalised
// covariance: second differences annihilate constants and lines, so each noise type has one in
// closed form (per sample, τ0 the interval):
//
//   white rate N          −(N²/τ0)·|h|/2
//   bias instability B    (B²/2π)·h²·ln|h|        (flicker: 1/f rate)
//   rate random walk K    (K²τ0/12)·|h|³          (the walk averaged over each sample)
//   quantization Q        (Q/τ0)²·[h = 0]         (white angle noise)
//
// and each gives that term's Allan variance exactly (white, walk, quantization) or from a few
// samples on (flicker). The rate ramp is not noise: it shifts every Δ by m²·R·τ0, which adds
// 4·D·D'·Σ R(k − l) to the covariance. So
//
//   Cov(σ̂²(m), σ̂²(m')) = Σ_d c(d)·(2R(d)² + 4DD'R(d)) / (4m²m'²nn'),
//
// c(d) the pairs (k, l) with k − l = d. R vanishes beyond −2m ≤ d ≤ 2m' but for the flicker's
// tail (as 1/d²); between the taps' crossings it is smooth, a polynomial but for the flicker's
// logarithm, so long stretches are integrated (Gauss–Legendre, with the Euler–Maclaurin end
// terms) and short ones summed. This is the exact covariance the overlapping points share,
// which the SP 1065 edf gives only for the diagonal and one noise type at a time.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <span>

#include "core/noise/noise_amplitudes.hpp"

namespace gyrocal {

struct AllanCovariance {
  Eigen::VectorXd avar;        // E σ̂²(m_i), the model's Allan variance at each cluster size
  Eigen::MatrixXd covariance;  // Cov(σ̂²(m_i), σ̂²(m_j))
};

// For a record of `samples` rate samples at `rate_hz` with the noise `a`, at the cluster sizes
// `m` (each ≤ (samples − 1)/2).
AllanCovariance allan_variance_covariance(const NoiseAmplitudes& a, double rate_hz, int64_t samples,
                                          std::span<const int64_t> m);

}  // namespace gyrocal
