// A condition the program itself guarantees, never one that input decides (that is a Result's
// error, core/base/result.hpp). Broken, it is a bug in gyrocal: the condition and its place go
// to standard error and the program aborts, in every build, rather than go on with a state
// nothing was written for.
#pragma once

#include <cstdio>
#include <cstdlib>

#define GYROCAL_INVARIANT(condition)                                                         \
  do {                                                                                       \
    if (!(condition)) {                                                                      \
      std::fprintf(stderr, "gyrocal: internal error at %s:%d: %s does not hold\n", __FILE__, \
                   __LINE__, #condition);                                                    \
      std::abort();                                                                          \
    }                                                                                        \
  } while (0)
