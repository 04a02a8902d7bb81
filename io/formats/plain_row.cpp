#include "io/formats/plain_row.hpp"

#include <cstdint>
#include <cstring>
#include <utility>

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define GYROCAL_PLAIN_ROW_SSE41 1
#include <immintrin.h>
#endif

namespace gyrocal {
namespace {

constexpr double kPow10[] = {1e0, 1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7, 1e8,
                             1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16};
constexpr uint64_t kMantissaLimit = uint64_t{1} << 53;

// -value when `negative`, without a branch: a log's signs come at random, and a mispredicted
// branch a field cost more than the rest of its parse.
inline double with_sign(double value, bool negative) {
  uint64_t bits;
  std::memcpy(&bits, &value, 8);
  bits ^= static_cast<uint64_t>(negative) << 63;
  std::memcpy(&value, &bits, 8);
  return value;
}

uint64_t load8(const char* p) {
  uint64_t w;
  std::memcpy(&w, p, 8);
  return w;
}

// The row's field ends (its commas, then `end`), or false when their count is not the header's.
// comma_bits(q) has bit i set when q[i] is a comma, for i < kBlock.
template <ptrdiff_t kBlock, class CommaBits>
inline bool field_ends(const char* b, const char* e, size_t field_count, const char** ends,
                       CommaBits comma_bits) {
  if (field_count == 0 || field_count > PlainRowFormat::kMaxFields) return false;
  size_t commas = 0;
  for (const char* q = b; q < e; q += kBlock) {
    uint32_t m = comma_bits(q);
    if (e - q < kBlock) m &= (uint32_t{1} << (e - q)) - 1;
    for (; m; m &= m - 1) {
      if (commas + 1 >= field_count) return false;
      ends[commas++] = q + __builtin_ctz(m);
    }
  }
  if (commas + 1 != field_count) return false;
  ends[commas] = e;
  return true;
}

template <class ParseField>
inline bool parse_fields(const char* b, const char** ends, const PlainRowFormat& format,
                         double* values, ParseField parse_field) {
  const char* start = b;
  for (size_t f = 0; f < format.field_count; ++f) {
    const int column = format.field_column[f];
    if (column >= 0 && !parse_field(start, ends[f], values[column])) return false;
    start = ends[f] + 1;
  }
  return true;
}

// ---- Portable: eight characters a step in a 64-bit word ----

// Bit 7 of each byte of w that is not an ASCII digit.
uint64_t non_digit_bytes(uint64_t w) {
  const uint64_t t = w ^ 0x3030303030303030;  // digits become 0..9, nothing else does
  return (((t & 0x7F7F7F7F7F7F7F7F) + 0x7676767676767676) | t) & 0x8080808080808080;
}

// The value of the first n (0..8) characters of w, all digits, first the most significant.
uint64_t digits_value(uint64_t w, int n) {
  if (n == 0) return 0;
  uint64_t t = (w & 0x0F0F0F0F0F0F0F0F) << (8 * (8 - n));  // leading zeros fill the low bytes
  t = (t * 2561) >> 8 & 0x00FF00FF00FF00FF;
  t = (t * 6553601) >> 16 & 0x0000FFFF0000FFFF;
  return (t * 42949672960001) >> 32;
}

uint64_t low_bytes_mask(ptrdiff_t n) {  // n in 0..8
  return n >= 8 ? ~uint64_t{0} : (uint64_t{1} << (8 * n)) - 1;
}

bool field_portable(const char* p, const char* e, double& out) {
  const bool negative = p != e && *p == '-';
  p += negative;
  const ptrdiff_t length = e - p;
  if (length <= 0 || length > 16) return false;
  const uint64_t w0 = load8(p), w1 = load8(p + 8);
  const uint64_t odd0 = non_digit_bytes(w0) & low_bytes_mask(length);
  const uint64_t odd1 = length > 8 ? non_digit_bytes(w1) & low_bytes_mask(length - 8) : 0;
  int point;  // the index of the '.', or length without one
  if (odd0) {
    point = __builtin_ctzll(odd0) >> 3;
    if ((odd0 & (odd0 - 1)) || odd1) return false;
  } else if (odd1) {
    point = 8 + (__builtin_ctzll(odd1) >> 3);
    if (odd1 & (odd1 - 1)) return false;
  } else {
    point = static_cast<int>(length);
  }
  const bool has_point = point < length;
  if (has_point && p[point] != '.') return false;
  const int fraction_digits = has_point ? static_cast<int>(length) - point - 1 : 0;
  if (point > 8 || fraction_digits > 8 || point + fraction_digits == 0) return false;
  const uint64_t whole = digits_value(w0, point);
  const uint64_t fraction = digits_value(load8(p + point + 1), fraction_digits);
  static constexpr uint64_t kScale[] = {1,      10,      100,      1000,     10000,
                                        100000, 1000000, 10000000, 100000000};
  const uint64_t mantissa = whole * kScale[fraction_digits] + fraction;
  if (mantissa >= kMantissaLimit) return false;
  const double value = static_cast<double>(mantissa) / kPow10[fraction_digits];
  out = with_sign(value, negative);
  return true;
}

// Bit i set where q[i] is the byte `c`, for i < 8.
uint32_t byte_bits_portable(const char* q, char c) {
  const uint64_t x = load8(q) ^ (0x0101010101010101 * static_cast<uint8_t>(c));  // c → zero
  const uint64_t high = ~(((x & 0x7F7F7F7F7F7F7F7F) + 0x7F7F7F7F7F7F7F7F) | x) & 0x8080808080808080;
  return static_cast<uint32_t>((high >> 7) * 0x0102040810204080 >> 56);  // byte i's bit → bit i
}

bool parse_fields_portable(const char* b, const char** ends, const PlainRowFormat& format,
                           double* values) {
  return parse_fields(b, ends, format, values, [](const char* p, const char* q, double& x) {
    return field_portable(p, q, x);
  });
}

bool row_portable(const char* b, const char* e, const PlainRowFormat& format, double* values) {
  const char* ends[PlainRowFormat::kMaxFields];
  if (!field_ends<8>(b, e, format.field_count, ends,
                     [](const char* q) { return byte_bits_portable(q, ','); }))
    return false;
  return parse_fields_portable(b, ends, format, values);
}

// The row's end: the '\r' before a '\n' is not the last field's.
inline const char* without_cr(const char* line, const char* newline) {
  return newline > line && newline[-1] == '\r' ? newline - 1 : newline;
}

// The line's field ends and its '\n', found in the same loads; nullptr where the line is not a
// row of field_count fields ending before `limit`.
template <ptrdiff_t kBlock, class Bits>
inline const char* line_ends(const char* b, const char* limit, size_t field_count,
                             const char** ends, Bits bits) {
  if (field_count == 0 || field_count > PlainRowFormat::kMaxFields) return nullptr;
  size_t commas = 0;
  for (const char* q = b; q < limit; q += kBlock) {
    auto [m, nl] = bits(q);
    if (limit - q < kBlock) {
      const uint32_t inside = (uint32_t{1} << (limit - q)) - 1;
      m &= inside;
      nl &= inside;
    }
    if (nl) m &= (nl & (0 - nl)) - 1;  // the commas before the line's end
    for (; m; m &= m - 1) {
      if (commas + 1 >= field_count) return nullptr;
      ends[commas++] = q + __builtin_ctz(m);
    }
    if (nl) {
      if (commas + 1 != field_count) return nullptr;
      const char* newline = q + __builtin_ctz(nl);
      ends[commas] = without_cr(b, newline);
      return newline;
    }
  }
  return nullptr;
}

const char* line_portable(const char* b, const char* limit, const PlainRowFormat& format,
                          double* values) {
  const char* ends[PlainRowFormat::kMaxFields];
  const char* newline = line_ends<8>(b, limit, format.field_count, ends, [](const char* q) {
    return std::pair{byte_bits_portable(q, ','), byte_bits_portable(q, '\n')};
  });
  if (!newline || !parse_fields_portable(b, ends, format, values)) return nullptr;
  return newline + 1;
}

// ---- SSE4.1: a field's sixteen characters at once ----
#if GYROCAL_PLAIN_ROW_SSE41
#pragma GCC push_options
#pragma GCC target("sse4.1")

// For a field of `length` characters with its point at `point` (== length: none), the shuffle
// that drops the point and puts the digits at the end of 16 bytes, zeros before them.
struct DigitShuffles {
  alignas(16) uint8_t mask[17][17][16];
  constexpr DigitShuffles() : mask{} {
    for (int length = 0; length <= 16; ++length)
      for (int point = 0; point <= length; ++point) {
        const int digits = point < length ? length - 1 : length;
        for (int j = 0; j < 16; ++j) {
          const int digit = j - (16 - digits);  // which digit lands in byte j
          mask[length][point][j] =
              digit < 0 ? 0x80 : static_cast<uint8_t>(digit < point ? digit : digit + 1);
        }
      }
  }
};
constexpr DigitShuffles kDigitShuffles;

inline bool field_sse41(const char* p, const char* e, double& out) {
  const bool negative = *p == '-';
  p += negative;
  const ptrdiff_t length = e - p;
  if (length <= 0 || length > 16) return false;
  const __m128i text = _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
  const __m128i values = _mm_sub_epi8(text, _mm_set1_epi8('0'));
  const __m128i is_digit = _mm_cmpeq_epi8(_mm_min_epu8(values, _mm_set1_epi8(9)), values);
  const uint32_t odd =
      ~static_cast<uint32_t>(_mm_movemask_epi8(is_digit)) & ((uint32_t{1} << length) - 1);
  if (odd & (odd - 1)) return false;  // more than one non-digit
  const int point = odd ? __builtin_ctz(odd) : static_cast<int>(length);
  if (odd && p[point] != '.') return false;
  const int fraction_digits = odd ? static_cast<int>(length) - point - 1 : 0;
  if (point + fraction_digits == 0) return false;
  const __m128i digits = _mm_shuffle_epi8(
      values, _mm_load_si128(reinterpret_cast<const __m128i*>(kDigitShuffles.mask[length][point])));
  // Pairs, then groups of four, then of eight digits.
  const __m128i pairs = _mm_maddubs_epi16(digits, _mm_set1_epi16(0x010A));
  const __m128i fours = _mm_madd_epi16(pairs, _mm_set1_epi32(0x00010064));
  const __m128i eights = _mm_madd_epi16(_mm_packus_epi32(fours, fours), _mm_set1_epi32(0x00012710));
  const uint64_t mantissa = static_cast<uint64_t>(_mm_cvtsi128_si32(eights)) * 100000000 +
                            static_cast<uint32_t>(_mm_extract_epi32(eights, 1));
  if (mantissa >= kMantissaLimit) return false;
  const double value = static_cast<double>(mantissa) / kPow10[fraction_digits];
  out = with_sign(value, negative);
  return true;
}

inline bool parse_fields_sse41(const char* b, const char** ends, const PlainRowFormat& format,
                               double* values) {
  const char* start = b;
  for (size_t f = 0; f < format.field_count; ++f) {
    const int column = format.field_column[f];
    if (column >= 0 && !field_sse41(start, ends[f], values[column])) return false;
    start = ends[f] + 1;
  }
  return true;
}

inline uint32_t bytes_equal(__m128i bytes, char c) {
  return static_cast<uint32_t>(_mm_movemask_epi8(_mm_cmpeq_epi8(bytes, _mm_set1_epi8(c))));
}

// The loops of field_ends and line_ends, written out: a helper compiled for the default target
// cannot be inlined with this code inside it.
bool row_sse41(const char* b, const char* e, const PlainRowFormat& format, double* values) {
  const size_t field_count = format.field_count;
  if (field_count == 0 || field_count > PlainRowFormat::kMaxFields) return false;
  const char* ends[PlainRowFormat::kMaxFields];
  size_t commas = 0;
  for (const char* q = b; q < e; q += 16) {
    uint32_t m = bytes_equal(_mm_loadu_si128(reinterpret_cast<const __m128i*>(q)), ',');
    if (e - q < 16) m &= (uint32_t{1} << (e - q)) - 1;
    for (; m; m &= m - 1) {
      if (commas + 1 >= field_count) return false;
      ends[commas++] = q + __builtin_ctz(m);
    }
  }
  if (commas + 1 != field_count) return false;
  ends[commas] = e;
  return parse_fields_sse41(b, ends, format, values);
}

const char* line_sse41(const char* b, const char* limit, const PlainRowFormat& format,
                       double* values) {
  const size_t field_count = format.field_count;
  if (field_count == 0 || field_count > PlainRowFormat::kMaxFields) return nullptr;
  const char* ends[PlainRowFormat::kMaxFields];
  size_t commas = 0;
  for (const char* q = b; q < limit; q += 16) {
    const __m128i bytes = _mm_loadu_si128(reinterpret_cast<const __m128i*>(q));
    uint32_t m = bytes_equal(bytes, ','), nl = bytes_equal(bytes, '\n');
    if (limit - q < 16) {
      const uint32_t inside = (uint32_t{1} << (limit - q)) - 1;
      m &= inside;
      nl &= inside;
    }
    if (nl) m &= (nl & (0 - nl)) - 1;  // the commas before the line's end
    for (; m; m &= m - 1) {
      if (commas + 1 >= field_count) return nullptr;
      ends[commas++] = q + __builtin_ctz(m);
    }
    if (nl) {
      if (commas + 1 != field_count) return nullptr;
      const char* newline = q + __builtin_ctz(nl);
      ends[commas] = without_cr(b, newline);
      return parse_fields_sse41(b, ends, format, values) ? newline + 1 : nullptr;
    }
  }
  return nullptr;
}

#pragma GCC pop_options
#endif

}  // namespace

PlainParser plain_parser() {
#if GYROCAL_PLAIN_ROW_SSE41
  if (__builtin_cpu_supports("sse4.1")) return {"sse4.1", row_sse41, line_sse41};
#endif
  return {"portable", row_portable, line_portable};
}

std::vector<PlainParser> plain_parsers() {
  std::vector<PlainParser> all = {{"portable", row_portable, line_portable}};
#if GYROCAL_PLAIN_ROW_SSE41
  if (__builtin_cpu_supports("sse4.1")) all.push_back({"sse4.1", row_sse41, line_sse41});
#endif
  return all;
}

}  // namespace gyrocal
