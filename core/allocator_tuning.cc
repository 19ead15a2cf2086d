#include "core/allocator_tuning.h"

#include <cstdlib>  // any libc header defines __GLIBC__ (through <features.h>); the test below needs one

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace rovio {

void ReuseFreedImageMemory() {
#if defined(__GLIBC__)
  constexpr int kMiB = 1 << 20;
  mallopt(M_MMAP_THRESHOLD, 64 * kMiB);  // larger blocks still get their own mapping
  mallopt(M_TRIM_THRESHOLD, 256 * kMiB);
  mallopt(M_TOP_PAD, 16 * kMiB);
#endif
}

}  // namespace rovio
