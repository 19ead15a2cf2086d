// One libFuzzer executable per target: fuzz_<target> (tests/fuzz/CMakeLists.txt
// defines ROVIO_FUZZ_TARGET). docs/fuzzing.md.

#include <cstddef>
#include <cstdint>

#include "tests/fuzz/fuzz_targets.h"

#define ROVIO_FUZZ_CONCAT2(a, b) a##b
#define ROVIO_FUZZ_CONCAT(a, b) ROVIO_FUZZ_CONCAT2(a, b)

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  rovio::fuzz::ROVIO_FUZZ_CONCAT(FuzzOne_, ROVIO_FUZZ_TARGET)(data, size);
  return 0;
}
