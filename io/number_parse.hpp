// Decimal number parsing for CSV fields, fast on the common case and exact on every case.
//
// Plain decimals with at most 19 significant digits and a small exponent are assembled as an
// integer mantissa times a power of ten; when the mantissa fits in 53 bits and |exponent| ≤ 22
// the result is the correctly rounded double (Clinger's fast path). Everything else goes to
// std::from_chars, which is exact but slower.
#pragma once

#include <charconv>
#include <cstdint>

namespace gyrocal {

inline bool parse_double(const char* begin, const char* end, double& out) {
  static constexpr double kPow10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                      1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                      1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
  const char* p = begin;
  bool negative = false;
  if (p != end && (*p == '-' || *p == '+')) negative = *p++ == '-';
  uint64_t mantissa = 0;
  int digits = 0, exponent = 0;
  bool dropped = false;
  const char* digits_start = p;
  while (p != end && *p >= '0' && *p <= '9') {
    if (digits < 19) {
      mantissa = mantissa * 10 + static_cast<uint64_t>(*p - '0');
      if (mantissa) ++digits;
    } else {
      ++exponent;
    }
    ++p;
  }
  bool any_digit = p != digits_start;
  if (p != end && *p == '.') {
    ++p;
    const char* frac_start = p;
    while (p != end && *p >= '0' && *p <= '9') {
      if (digits < 19) {
        mantissa = mantissa * 10 + static_cast<uint64_t>(*p - '0');
        if (mantissa) ++digits;
        --exponent;
      } else {
        dropped = true;
      }
      ++p;
    }
    any_digit = any_digit || p != frac_start;
  }
  if (any_digit && !dropped && p == end && mantissa < (uint64_t{1} << 53) && exponent >= -22 && exponent <= 0) {
    const double value = static_cast<double>(mantissa) / kPow10[-exponent];
    out = negative ? -value : value;
    return true;
  }
  // Exponents, long mantissas, inf/nan spellings and errors: the exact general parser.
  const char* start = begin != end && *begin == '+' ? begin + 1 : begin;
  const auto [ptr, ec] = std::from_chars(start, end, out);
  return ec == std::errc() && ptr == end;
}

}  // namespace gyrocal
