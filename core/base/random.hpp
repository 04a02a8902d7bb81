// A small, fast, seedable generator for the simulators (the bench in io/, the noise fit's
// bootstrap): xoshiro256++ (Blackman & Vigna) with splitmix64 seeding, and normal deviates by the
// ziggurat method (Marsaglia & Tsang 2000, 128 layers), taking the layer index and the sample from
// separate bits of one 64-bit draw (Doornik's remedy for the original's correlation). Deterministic
// for a seed on every platform, unlike std::normal_distribution, and an order of magnitude faster
// than the polar method: the simulator draws nine deviates per sample.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>

namespace gyrocal {

class Random {
 public:
  explicit Random(uint64_t seed) {
    for (uint64_t& word : s_) word = splitmix64(seed);
  }

  uint64_t next() {
    const uint64_t result = rotl(s_[0] + s_[3], 23) + s_[0];
    const uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }

  // Uniform in [0, 1).
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

  // Standard normal.
  double normal() {
    const Tables& z = tables();
    for (;;) {
      const uint64_t bits = next();
      const auto hz = static_cast<int32_t>(static_cast<uint32_t>(bits));
      const auto iz = static_cast<unsigned>((bits >> 32) & 127);
      const double x = hz * z.w[iz];
      if (static_cast<uint32_t>(std::abs(static_cast<int64_t>(hz))) < z.k[iz]) return x;
      if (iz == 0) {
        // The tail beyond r, by Marsaglia's exponential method.
        double tx, ty;
        do {
          tx = -std::log(1.0 - uniform()) / kR;
          ty = -std::log(1.0 - uniform());
        } while (ty + ty < tx * tx);
        return hz > 0 ? kR + tx : -kR - tx;
      }
      if (z.f[iz] + uniform() * (z.f[iz - 1] - z.f[iz]) < std::exp(-0.5 * x * x)) return x;
    }
  }

  static uint64_t splitmix64(uint64_t& x) {
    uint64_t z = (x += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }

 private:
  static constexpr double kR = 3.442619855899;  // start of the tail
  struct Tables {
    std::array<uint32_t, 128> k;
    std::array<double, 128> w, f;
    Tables() {
      const double m1 = 2147483648.0, vn = 9.91256303526217e-3;
      double dn = kR, tn = dn;
      const double q = vn / std::exp(-0.5 * dn * dn);
      k[0] = static_cast<uint32_t>((dn / q) * m1);
      k[1] = 0;
      w[0] = q / m1;
      w[127] = dn / m1;
      f[0] = 1.0;
      f[127] = std::exp(-0.5 * dn * dn);
      for (int i = 126; i >= 1; --i) {
        dn = std::sqrt(-2.0 * std::log(vn / dn + std::exp(-0.5 * dn * dn)));
        k[i + 1] = static_cast<uint32_t>((dn / tn) * m1);
        tn = dn;
        f[i] = std::exp(-0.5 * dn * dn);
        w[i] = dn / m1;
      }
    }
  };
  // Constant tables, built once: the same for every generator.
  static const Tables& tables() {
    static const Tables t;
    return t;
  }
  static uint64_t rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  uint64_t s_[4];
};

}  // namespace gyrocal
