#include "survey/util/process.h"

#include <cstdlib>  // first, for __GLIBC__ (features.h)

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace survey {

// glibc serves blocks above its mmap threshold (128 kB, raised dynamically
// only up to the largest block freed so far) with fresh mmaps and returns
// freed heap tops to the kernel, so every tile paid page faults on first
// touch of its buffers.
void KeepLargeBuffersInTheHeap() {
#if defined(__GLIBC__)
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
  mallopt(M_TOP_PAD, 64 << 20);
#endif
}

}  // namespace survey
