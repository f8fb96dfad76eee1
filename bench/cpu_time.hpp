#pragma once
// CPU time of the whole process, for benchmarks on shared hosts: time the host gives to other
// guests (steal) is not in it, so ratios of CPU times hold where ratios of wall times do not.
// The threads' run times are brought up to date at scheduler ticks, so calls much shorter than
// ≈ 0.1 s are not resolved.
#include <ctime>

namespace fastwake::bench {

/// CPU seconds of the process so far, all threads (CLOCK_PROCESS_CPUTIME_ID).
inline double process_cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

}  // namespace fastwake::bench
