// Large buffers touched once, in order (a log read whole, a record's running sums): 2 MiB
// pages make their first touch ~500 times fewer page faults, which on a virtual machine cost
// more than the reading itself.
#pragma once

#include <cstddef>

namespace gyrocal {

// From how many bytes a buffer is worth the advice.
inline constexpr size_t kHugePagesFrom = size_t{8} << 20;

// Advice only, on the whole 2 MiB pages inside [data, data + bytes): ignored where the kernel
// does not support it.
void ask_for_huge_pages(void* data, size_t bytes);

}  // namespace gyrocal
