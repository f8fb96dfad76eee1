#pragma once
// Process-wide allocator settings for FastWake's programs (not for the libraries: a host program
// keeps its own).
//
// Every fast evaluation allocates tens of MB of buffers (the split segments, the trees' copies in
// tree order, Morton keys) and frees them at its end. glibc serves blocks above its mmap threshold
// with fresh mappings, so each evaluation faulted in and zeroed new pages and unmapped them again:
// about 5 % of a long-wake FMM evaluation (docs/performance.md, "A real free wake"). Raising the
// threshold to glibc's largest (32 MiB on 64-bit) and not trimming the heap keeps the freed blocks
// for the next evaluation; peak memory is what the run needed anyway.
#include <cstdlib>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace fastwake {

inline void keep_freed_memory() {
#if defined(__GLIBC__)
  mallopt(M_MMAP_THRESHOLD, 32 * 1024 * 1024);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
#endif
}

}  // namespace fastwake
