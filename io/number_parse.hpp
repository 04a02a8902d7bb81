// Decimal number parsing for CSV fields, fast on the common case and exact on every case.
//
// Plain decimals ([sign] digits [. digits]) with at most 19 digits are assembled as an integer
// mantissa and divided by a power of ten; when the mantissa fits in 53 bits and the power is at
// most 10²², both are exact doubles and the quotient is the correctly rounded result
// (Clinger's fast path). Everything else — exponents, long mantissas, inf/nan — goes to
// std::from_chars, which is exact but several times slower.
#pragma once

#include <charconv>
#include <cstddef>
#include <cstdint>
#include <cstring>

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

// How many bytes past a field's end parse_plain_field may read (never use): a reader keeps
// this much readable memory after its data.
inline constexpr size_t kParsePadding = 16;

namespace detail {
inline uint64_t load8(const char* p) {
  uint64_t w;
  std::memcpy(&w, p, 8);
  return w;
}
// Bit 7 of each byte of w that is not an ASCII digit.
inline uint64_t non_digit_bytes(uint64_t w) {
  const uint64_t t = w ^ 0x3030303030303030;  // digits become 0..9, nothing else does
  return (((t & 0x7F7F7F7F7F7F7F7F) + 0x7676767676767676) | t) & 0x8080808080808080;
}
// The value of the first n (0..8) characters of w, all digits, first the most significant.
inline uint64_t eight_digits_value(uint64_t w, int n) {
  if (n == 0) return 0;
  uint64_t t = (w & 0x0F0F0F0F0F0F0F0F) << (8 * (8 - n));  // leading zeros fill the low bytes
  t = (t * 2561) >> 8 & 0x00FF00FF00FF00FF;
  t = (t * 6553601) >> 16 & 0x0000FFFF0000FFFF;
  return (t * 42949672960001) >> 32;
}
}  // namespace detail

// The field [p, e) when it is a plain decimal of at most 8 integer and 8 fraction digits and
// 16 characters after the sign, as
// instrument logs write them; false for anything else (the caller then uses
// parse_double_prefix, which decides). Branch-light (SWAR: eight characters a step) and exact
// (the same Clinger fast path). Reads up to kParsePadding bytes past e.
inline bool parse_plain_field(const char* p, const char* e, double& out) {
  static constexpr double kPow10[] = {1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8};
  const bool negative = p != e && *p == '-';
  p += negative;
  const ptrdiff_t length = e - p;
  if (length <= 0 || length > 16) return false;
  const uint64_t w0 = detail::load8(p), w1 = detail::load8(p + 8);
  // Non-digits among the field's characters: none, or one '.' that is not the whole field.
  const uint64_t keep0 = length >= 8 ? ~uint64_t{0} : (uint64_t{1} << (8 * length)) - 1;
  const uint64_t keep1 = length >= 16  ? ~uint64_t{0}
                         : length <= 8 ? 0
                                       : (uint64_t{1} << (8 * (length - 8))) - 1;
  const uint64_t odd0 = detail::non_digit_bytes(w0) & keep0;
  const uint64_t odd1 = detail::non_digit_bytes(w1) & keep1;
  int integer_digits;
  if (odd0) {
    integer_digits = __builtin_ctzll(odd0) >> 3;
    if ((odd0 & (odd0 - 1)) || odd1 || p[integer_digits] != '.') return false;
  } else if (odd1) {
    integer_digits = 8 + (__builtin_ctzll(odd1) >> 3);
    if ((odd1 & (odd1 - 1)) || p[integer_digits] != '.') return false;
  } else {
    if (length > 8) return false;  // more than 8 integer digits: the general parser
    out = static_cast<double>(detail::eight_digits_value(w0, static_cast<int>(length)));
    out = negative ? -out : out;
    return true;
  }
  const int fraction_digits = static_cast<int>(length) - integer_digits - 1;
  if (integer_digits > 8 || fraction_digits > 8 || integer_digits + fraction_digits == 0)
    return false;
  const uint64_t whole = detail::eight_digits_value(w0, integer_digits);
  const uint64_t fraction =
      detail::eight_digits_value(detail::load8(p + integer_digits + 1), fraction_digits);
  const uint64_t mantissa = whole * static_cast<uint64_t>(kPow10[fraction_digits]) + fraction;
  if (mantissa >= (uint64_t{1} << 53)) return false;
  const double value = static_cast<double>(mantissa) / kPow10[fraction_digits];
  out = negative ? -value : value;
  return true;
}

// The whole of [begin, end) must be the number.
inline bool parse_double(const char* begin, const char* end, double& out) {
  return parse_double_prefix(begin, end, out) == end;
}

}  // namespace gyrocal
