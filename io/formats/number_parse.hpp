// Decimal number parsing for CSV fields, fast on the common case and exact on every case.
//
// Plain decimals ([sign] digits [. digits]) with at most 19 digits are assembled as an integer
// mantissa and divided by a power of ten; when the mantissa fits in 53 bits and the power is at
// most 10²², both are exact doubles and the quotient is the correctly rounded result
// (Clinger's fast path). Everything else — exponents, long mantissas, inf/nan — goes to
// std::from_chars, which is exact but several times slower.
#pragma once

#include <charconv>
#include <cstdint>

namespace gyrocal {

// Parses the number that starts at `p` and ends at the first character that cannot continue
// it (`stop` is a field separator: ','); returns the end, or nullptr when the text there is not
// a number.
inline const char* parse_double_prefix(const char* p, const char* end, double& out) {
  static constexpr double kPow10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                      1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                      1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
  const char* const begin = p;
  bool negative = false;
  if (p != end && (*p == '-' || *p == '+')) negative = *p++ == '-';
  uint64_t mantissa = 0;
  int digits = 0, fraction_digits = 0;
  while (p != end && static_cast<unsigned char>(*p - '0') < 10) {
    mantissa = mantissa * 10 + static_cast<uint64_t>(*p++ - '0');
    ++digits;
  }
  if (p != end && *p == '.') {
    ++p;
    while (p != end && static_cast<unsigned char>(*p - '0') < 10) {
      mantissa = mantissa * 10 + static_cast<uint64_t>(*p++ - '0');
      ++fraction_digits;
    }
  }
  const bool plain_end = p == end || *p == ',' || *p == ' ' || *p == '\t';
  if (plain_end && digits + fraction_digits > 0 && digits + fraction_digits <= 19 &&
      mantissa < (uint64_t{1} << 53) && fraction_digits <= 22) {
    const double value = static_cast<double>(mantissa) / kPow10[fraction_digits];
    out = negative ? -value : value;
    return p;
  }
  // The general parser, on the whole field.
  const char* field_end = p;
  while (field_end != end && *field_end != ',' && *field_end != ' ' && *field_end != '\t')
    ++field_end;
  const char* start = begin != end && *begin == '+' ? begin + 1 : begin;
  const auto [ptr, ec] = std::from_chars(start, field_end, out);
  if (ec != std::errc() || ptr != field_end) return nullptr;
  return field_end;
}

// The whole of [begin, end) must be the number.
inline bool parse_double(const char* begin, const char* end, double& out) {
  return parse_double_prefix(begin, end, out) == end;
}

}  // namespace gyrocal
