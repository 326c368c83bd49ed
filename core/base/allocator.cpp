#include "base/allocator.hpp"

#include <malloc.h>

namespace parallax {

void keepFrameBuffersInHeap() {
#if defined(__GLIBC__)
    mallopt(M_MMAP_THRESHOLD, 64 << 20);  // blocks below 64 MiB come from the heap
    mallopt(M_TRIM_THRESHOLD, 256 << 20); // and up to 256 MiB of free heap is kept
#endif
}

}  // namespace parallax
