#pragma once
// FP64 fused multiply-add chains: the yardstick for the direct kernel's fraction of peak
// (bench/fma_peak.cpp alone, bench/direct_benchmark.cpp paired with the kernel). Ten independent
// chains per thread hide the FMA latency; the widest ISA the CPU supports is picked at run time.
#include <immintrin.h>
#include <omp.h>

namespace fastwake::bench {

inline constexpr int kFmaChains = 10;

__attribute__((target("avx512f"))) inline double fma_chains_avx512(long iters) {
  __m512d a[kFmaChains];
  for (int k = 0; k < kFmaChains; ++k) a[k] = _mm512_set1_pd(1.0 + 1e-3 * k);
  const __m512d b = _mm512_set1_pd(0.9999999), c = _mm512_set1_pd(1e-7);
  for (long i = 0; i < iters; ++i)
    for (int k = 0; k < kFmaChains; ++k) a[k] = _mm512_fmadd_pd(a[k], b, c);
  __m512d s = a[0];
  for (int k = 1; k < kFmaChains; ++k) s = _mm512_add_pd(s, a[k]);
  alignas(64) double out[8];
  _mm512_store_pd(out, s);
  double r = 0;
  for (double v : out) r += v;
  return r;
}

__attribute__((target("avx2,fma"))) inline double fma_chains_avx2(long iters) {
  __m256d a[kFmaChains];
  for (int k = 0; k < kFmaChains; ++k) a[k] = _mm256_set1_pd(1.0 + 1e-3 * k);
  const __m256d b = _mm256_set1_pd(0.9999999), c = _mm256_set1_pd(1e-7);
  for (long i = 0; i < iters; ++i)
    for (int k = 0; k < kFmaChains; ++k) a[k] = _mm256_fmadd_pd(a[k], b, c);
  __m256d s = a[0];
  for (int k = 1; k < kFmaChains; ++k) s = _mm256_add_pd(s, a[k]);
  alignas(32) double out[4];
  _mm256_store_pd(out, s);
  return out[0] + out[1] + out[2] + out[3];
}

/// Doubles per FMA instruction of the widest instruction set (0: no FMA on this CPU).
inline int fma_lanes() {
  if (__builtin_cpu_supports("avx512f")) return 8;
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) return 4;
  return 0;
}

/// Runs `iters` steps of the chains on each of `threads` OpenMP threads; the result is only there to
/// be kept (benchmark::DoNotOptimize). Flops: fma_chain_flops(threads, iters).
inline double run_fma_chains(int threads, long iters) {
  const int w = fma_lanes();
  double sink = 0;
#pragma omp parallel num_threads(threads) reduction(+ : sink)
  sink += w == 8 ? fma_chains_avx512(iters) : fma_chains_avx2(iters);
  return sink;
}

inline double fma_chain_flops(int threads, long iters) {
  return 2.0 * kFmaChains * fma_lanes() * static_cast<double>(iters) * threads;
}

}  // namespace fastwake::bench
