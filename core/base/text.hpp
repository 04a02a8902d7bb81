// printf-style formatting into a std::string, for the one-line reasons checks give. core links
// no formatting library; the C library's vsnprintf is enough for these.
#pragma once

#include <cstdarg>
#include <cstdio>
#include <string>
#include <vector>

namespace gyrocal {

#if defined(__GNUC__)
__attribute__((format(printf, 1, 2)))
#endif
inline std::string
strf(const char* format, ...) {
  va_list args;
  va_start(args, format);
  char small[256];
  va_list copy;
  va_copy(copy, args);
  const int n = std::vsnprintf(small, sizeof small, format, copy);
  va_end(copy);
  std::string out;
  if (n < static_cast<int>(sizeof small)) {
    out.assign(small, n > 0 ? static_cast<size_t>(n) : 0);
  } else {
    out.resize(static_cast<size_t>(n) + 1);
    std::vsnprintf(out.data(), out.size(), format, args);
    out.resize(static_cast<size_t>(n));
  }
  va_end(args);
  return out;
}

// "a, b, c": the parts with `separator` between them.
inline std::string joined(const std::vector<std::string>& parts, const char* separator = ", ") {
  std::string out;
  for (const std::string& p : parts) out += (out.empty() ? "" : separator) + p;
  return out;
}

}  // namespace gyrocal
