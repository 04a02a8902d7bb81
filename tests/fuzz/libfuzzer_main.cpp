// libFuzzer's entry point for one target, chosen at compile time (GYROCAL_FUZZ_TARGET).
#include "tests/fuzz/fuzz_targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  return gyrocal::fuzz::GYROCAL_FUZZ_TARGET(data, size);
}
