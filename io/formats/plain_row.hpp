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
// The same for the line at `line`, whose end it finds in the loads that find the commas: the
// row is the line up to its '\n' (which must come before `limit`), without a '\r' just before
// it. The next line's start, or nullptr (`values` partly written) when the row parser would
// decline that row or there is no '\n' before `limit`: a blank line, a comment, a line cut off.
using PlainLineParser = const char* (*)(const char* line, const char* limit,
                                        const PlainRowFormat& format, double* values);

// A parser of each kind, for one instruction set; all of them give the same values.
struct PlainParser {
  const char* name;
  PlainRowParser row;
  PlainLineParser line;
};
// The fastest this CPU runs.
PlainParser plain_parser();
// Every one this build has, the portable one first (for tests and benchmarks).
std::vector<PlainParser> plain_parsers();

}  // namespace gyrocal
