// The CSV reader's fast path: a row whose wanted fields are all plain decimals
// ([-]digits[.digits]: 16 characters after the sign at most, up to 8 digits on either side of
// the point), as instrument logs and gyrocal's own sessions write them. The separators are found
// first, sixteen bytes a step, so that the fields' parses do not wait on each other; each field is
// then converted whole — with SSE4.1 when the CPU has it (a shuffle drops the point and two
// multiply-adds combine the digits), eight characters a step otherwise. The value is the integer
// mantissa divided by a power of ten, exact and correctly rounded while the mantissa is below 2⁵³
// (Clinger's fast path), as in parse_double_prefix. Anything else — spaces, a '+', exponents,
// longer numbers, a wrong field count — is declined, and the reader's general parser decides and
// words the errors.
#pragma once

#include <cstddef>
#include <vector>

namespace gyrocal {

// Bytes past a row's end that the parsers may read (never use): a reader keeps this much
// readable memory after its data.
inline constexpr size_t kRowPadding = 16;

struct PlainRowFormat {
  size_t field_count = 0;             // fields in a row, as in the header (at most kMaxFields)
  const int* field_column = nullptr;  // for each field: its slot in `values`, or −1 to skip
  static constexpr size_t kMaxFields = 32;
};

// Fills values[field_column[f]] from the row [begin, end) (its terminator excluded); false,
// with `values` partly written, when the row is not the plain case.
using PlainRowParser = bool (*)(const char* begin, const char* end, const PlainRowFormat& format,
                                double* values);

// The fastest parser this CPU runs; all of them give the same values.
PlainRowParser plain_row_parser();
// Every parser this build has, the portable one first (for tests and benchmarks).
struct NamedPlainRowParser {
  const char* name;
  PlainRowParser parse;
};
std::vector<NamedPlainRowParser> plain_row_parsers();

}  // namespace gyrocal
