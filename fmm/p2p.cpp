#include "fmm/p2p.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <string>

// The source loop (fmm/p2p_body.inc) is compiled three times, once per instruction set, each in its
// own namespace under `#pragma GCC target`, and the widest one the CPU supports is picked at run
// time, so installed binaries need no -march=native. Only GCC on x86-64 gets the SIMD instances
// (the intrinsics live in this file and nowhere else); other compilers and CPUs get the portable one.
//
//   portable  plain double arithmetic, no contraction (the fmm target has -ffp-contract=off), square
//             roots and one division: the same operations in the same order as segment_velocity,
//             hence its bits (the compiler vectorises it over the 8 targets with SSE2 or NEON).
//   avx2      4 lanes × 2 registers, explicit FMA, square roots and one division per interaction.
//   avx512    8 lanes, explicit FMA, no square root and no division: two _mm512_rsqrt14_pd
//             (relative error < 2⁻¹⁴) per interaction, each refined to double precision by one
//             polynomial correction step (see rsqrt below; the form is in fmm/p2p_body.inc).
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#define FASTWAKE_X86_SIMD 1
#include <immintrin.h>
#else
#define FASTWAKE_X86_SIMD 0
#endif

#if defined(__GNUC__)
#define FASTWAKE_INLINE inline __attribute__((always_inline))
#else
#define FASTWAKE_INLINE inline
#endif

namespace fastwake {
namespace {

// Sources per chunk of precomputed per-source quantities (6 arrays × 256 doubles = 12 KiB, in L1).
constexpr int kChunk = 256;
constexpr double kInf = std::numeric_limits<double>::infinity();

// A single range as a list of one, for block_sum.
struct OneRange {
  const SegmentRange& s;
  int count;
  const SegmentRange& operator[](int) const { return s; }
};

namespace portable {

using V = double;
using Mask = bool;
constexpr int kLanes = 1;
constexpr bool kRsqrt = false;

FASTWAKE_INLINE V load(const double* p) { return *p; }
FASTWAKE_INLINE void store(double* p, V x) { *p = x; }
FASTWAKE_INLINE V bcast(double x) { return x; }
FASTWAKE_INLINE V add(V a, V b) { return a + b; }
FASTWAKE_INLINE V sub(V a, V b) { return a - b; }
FASTWAKE_INLINE V mul(V a, V b) { return a * b; }
FASTWAKE_INLINE V fmadd(V a, V b, V c) { return a * b + c; }  // not contracted: two roundings
FASTWAKE_INLINE V fmsub(V a, V b, V c) { return a * b - c; }
FASTWAKE_INLINE V vmax(V a, V b) { return a > b ? a : b; }
FASTWAKE_INLINE V vsqrt(V a) { return std::sqrt(a); }
FASTWAKE_INLINE V vdiv(V a, V b) { return a / b; }
[[maybe_unused]] FASTWAKE_INLINE V rsqrt(V a) { return 1.0 / std::sqrt(a); }
FASTWAKE_INLINE Mask keep_mask(V c2, V thr) { return !(c2 <= thr); }
FASTWAKE_INLINE Mask and_not_less(Mask k, V c2, V core) { return k & !(c2 < core); }
FASTWAKE_INLINE V keep(Mask k, V x) { return k ? x : 0.0; }
[[maybe_unused]] FASTWAKE_INLINE V keep_fmsub(Mask k, V a, V b, V c) { return k ? a * b - c : 0.0; }
FASTWAKE_INLINE V den_general(V c2, V core_n, int n) { return std::pow(std::pow(c2, n) + core_n, 1.0 / n); }

#define FASTWAKE_LANE_LOOP _Pragma("omp simd")
#include "fmm/p2p_body.inc"
#undef FASTWAKE_LANE_LOOP

}  // namespace portable

#if FASTWAKE_X86_SIMD
#define FASTWAKE_LANE_LOOP

#pragma GCC push_options
#pragma GCC target("avx2,fma")
namespace avx2 {

using V = __m256d;
using Mask = __m256d;
constexpr int kLanes = 4;
constexpr bool kRsqrt = false;

FASTWAKE_INLINE V load(const double* p) { return _mm256_loadu_pd(p); }
FASTWAKE_INLINE void store(double* p, V x) { _mm256_storeu_pd(p, x); }
FASTWAKE_INLINE V bcast(double x) { return _mm256_set1_pd(x); }
FASTWAKE_INLINE V add(V a, V b) { return _mm256_add_pd(a, b); }
FASTWAKE_INLINE V sub(V a, V b) { return _mm256_sub_pd(a, b); }
FASTWAKE_INLINE V mul(V a, V b) { return _mm256_mul_pd(a, b); }
FASTWAKE_INLINE V fmadd(V a, V b, V c) { return _mm256_fmadd_pd(a, b, c); }
FASTWAKE_INLINE V fmsub(V a, V b, V c) { return _mm256_fmsub_pd(a, b, c); }
FASTWAKE_INLINE V vmax(V a, V b) { return _mm256_max_pd(a, b); }  // a > b ? a : b, like the reference
FASTWAKE_INLINE V vsqrt(V a) { return _mm256_sqrt_pd(a); }
FASTWAKE_INLINE V vdiv(V a, V b) { return _mm256_div_pd(a, b); }
FASTWAKE_INLINE V rsqrt(V a) { return _mm256_div_pd(_mm256_set1_pd(1.0), _mm256_sqrt_pd(a)); }
// Unordered predicates so that NaN is kept (as in the reference: its zero test is false for NaN).
FASTWAKE_INLINE Mask keep_mask(V c2, V thr) { return _mm256_cmp_pd(c2, thr, _CMP_NLE_UQ); }
FASTWAKE_INLINE Mask and_not_less(Mask k, V c2, V core) { return _mm256_and_pd(k, _mm256_cmp_pd(c2, core, _CMP_NLT_UQ)); }
FASTWAKE_INLINE V keep(Mask k, V x) { return _mm256_and_pd(k, x); }
FASTWAKE_INLINE V keep_fmsub(Mask k, V a, V b, V c) { return _mm256_and_pd(k, _mm256_fmsub_pd(a, b, c)); }
FASTWAKE_INLINE V den_general(V c2, V core_n, int n) {
  alignas(32) double a[kLanes], c[kLanes];
  _mm256_store_pd(a, c2);
  _mm256_store_pd(c, core_n);
  for (int l = 0; l < kLanes; ++l) a[l] = std::pow(std::pow(a[l], n) + c[l], 1.0 / n);
  return _mm256_load_pd(a);
}

#include "fmm/p2p_body.inc"

}  // namespace avx2
#pragma GCC pop_options

#pragma GCC push_options
#pragma GCC target("avx512f")
namespace avx512 {

using V = __m512d;
using Mask = __mmask8;
constexpr int kLanes = 8;
constexpr bool kRsqrt = true;

FASTWAKE_INLINE V load(const double* p) { return _mm512_loadu_pd(p); }
FASTWAKE_INLINE void store(double* p, V x) { _mm512_storeu_pd(p, x); }
FASTWAKE_INLINE V bcast(double x) { return _mm512_set1_pd(x); }
FASTWAKE_INLINE V add(V a, V b) { return _mm512_add_pd(a, b); }
FASTWAKE_INLINE V sub(V a, V b) { return _mm512_sub_pd(a, b); }
FASTWAKE_INLINE V mul(V a, V b) { return _mm512_mul_pd(a, b); }
FASTWAKE_INLINE V fmadd(V a, V b, V c) { return _mm512_fmadd_pd(a, b, c); }
FASTWAKE_INLINE V fmsub(V a, V b, V c) { return _mm512_fmsub_pd(a, b, c); }
// (The maskz forms with a full mask are the plain instructions; the unmasked intrinsics pass an
// undefined source that GCC 12 reports as maybe-uninitialized.)
constexpr __mmask8 kAll = 0xFF;
FASTWAKE_INLINE V vmax(V a, V b) { return _mm512_maskz_max_pd(kAll, a, b); }  // a > b ? a : b, like the reference
FASTWAKE_INLINE V vsqrt(V a) { return _mm512_sqrt_pd(a); }
FASTWAKE_INLINE V vdiv(V a, V b) { return _mm512_div_pd(a, b); }

// 1/√x to double precision without a square root or division. y = rsqrt14(x) = x^(−1/2)(1 + δ),
// |δ| < 2⁻¹⁴; with e = 1 − x·y² (one fused rounding), x^(−1/2) = y(1 − e)^(−1/2)
//   = y + y·e·(1/2 + 3e/8 + 5e²/16) + O(35e⁴/128),   |e| < 2⁻¹³ ⇒ truncation < 0.27·2⁻⁵²,
// and the only full-size rounding is the last fused multiply-add: ≈ 1 ulp in all (tests/p2p_test.cpp).
// x = 0 gives NaN (masked by the caller's zero test, as the reference's on-line test).
FASTWAKE_INLINE V rsqrt(V x) {
  const V y = _mm512_maskz_rsqrt14_pd(kAll, x);
  const V e = _mm512_fnmadd_pd(x, _mm512_mul_pd(y, y), _mm512_set1_pd(1.0));
  V p = _mm512_fmadd_pd(e, _mm512_set1_pd(5.0 / 16.0), _mm512_set1_pd(3.0 / 8.0));
  p = _mm512_fmadd_pd(p, e, _mm512_set1_pd(0.5));
  return _mm512_fmadd_pd(_mm512_mul_pd(y, e), p, y);
}

// Unordered predicates so that NaN is kept (as in the reference: its zero test is false for NaN).
FASTWAKE_INLINE Mask keep_mask(V c2, V thr) { return _mm512_cmp_pd_mask(c2, thr, _CMP_NLE_UQ); }
FASTWAKE_INLINE Mask and_not_less(Mask k, V c2, V core) { return _mm512_mask_cmp_pd_mask(k, c2, core, _CMP_NLT_UQ); }
FASTWAKE_INLINE V keep(Mask k, V x) { return _mm512_maskz_mov_pd(k, x); }
FASTWAKE_INLINE V keep_fmsub(Mask k, V a, V b, V c) { return _mm512_maskz_fmsub_pd(k, a, b, c); }
FASTWAKE_INLINE V den_general(V c2, V core_n, int n) {
  alignas(64) double a[kLanes], c[kLanes];
  _mm512_store_pd(a, c2);
  _mm512_store_pd(c, core_n);
  for (int l = 0; l < kLanes; ++l) a[l] = std::pow(std::pow(a[l], n) + c[l], 1.0 / n);
  return _mm512_load_pd(a);
}

#include "fmm/p2p_body.inc"

}  // namespace avx512
#pragma GCC pop_options

#undef FASTWAKE_LANE_LOOP
#endif  // FASTWAKE_X86_SIMD

SimdIsa widest_isa() {
#if FASTWAKE_X86_SIMD
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx512f")) return SimdIsa::Avx512;
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) return SimdIsa::Avx2;
#endif
  return SimdIsa::Portable;
}

// The widest instruction set of this CPU, or a narrower one named by FASTWAKE_P2P_ISA
// ("portable", "avx2"), e.g. for results that are bit-identical across machines.
SimdIsa detect_isa() {
  const SimdIsa widest = widest_isa();
  const char* env = std::getenv("FASTWAKE_P2P_ISA");
  if (env == nullptr) return widest;
  for (SimdIsa isa : {SimdIsa::Portable, SimdIsa::Avx2, SimdIsa::Avx512})
    if (to_string(isa) == env && static_cast<int>(isa) <= static_cast<int>(widest)) return isa;
  return widest;
}

}  // namespace

std::string_view to_string(SimdIsa isa) {
  switch (isa) {
    case SimdIsa::Portable: return "portable";
    case SimdIsa::Avx2: return "avx2";
    case SimdIsa::Avx512: return "avx512";
  }
  return "?";
}

bool p2p_isa_available(SimdIsa isa) {
  static const SimdIsa widest = widest_isa();
  return static_cast<int>(isa) <= static_cast<int>(widest);
}

SimdIsa p2p_isa() {
  static const SimdIsa isa = detect_isa();
  return isa;
}

namespace {

void check_isa(SimdIsa isa) {
  if (!p2p_isa_available(isa))
    throw std::invalid_argument("p2p_block: this CPU has no " + std::string(to_string(isa)) + " instructions");
}

// The ranges' prepared quantities (or null), after checking that they cover the ranges' segments.
const P2pSources* prepared_of(const OneRange& r) {
  const P2pSources* p = r.s.prepared;
  if (p != nullptr && r.s.first + static_cast<size_t>(r.s.count) > p->size())
    throw std::invalid_argument("p2p_block: the range reaches past the prepared source quantities");
  return p;
}
const P2pSources* prepared_of(const SegmentRanges& r) {
  const P2pSources* p = r.prepared;
  if (p != nullptr && p->size() != r.segments->size())
    throw std::invalid_argument("p2p_block: the prepared source quantities are for another set of segments");
  return p;
}

template <int T = kTargetBlock, class Ranges>
void dispatch(SimdIsa isa, const SegmentKernel& kernel, const Ranges& s, const double* tx, const double* ty,
              const double* tz, double* u, double* v, double* w) {
  check_isa(isa);
  if (const P2pSources* p = prepared_of(s); p != nullptr && !p->fits(kernel, isa))
    throw std::invalid_argument(std::string("p2p_block: the prepared source quantities were made for another ") +
                                "kernel or instruction set (" + std::string(to_string(p->isa)) + ", running " +
                                std::string(to_string(isa)) + ")");
  switch (isa) {
#if FASTWAKE_X86_SIMD
    case SimdIsa::Avx512: avx512::run<T>(kernel, s, tx, ty, tz, u, v, w); return;
    case SimdIsa::Avx2: avx2::run<T>(kernel, s, tx, ty, tz, u, v, w); return;
#endif
    default: portable::run<T>(kernel, s, tx, ty, tz, u, v, w); return;
  }
}

void prepare_range(SimdIsa isa, const SegmentKernel& kernel, const SegmentRange& s, P2pSources& p) {
  switch (isa) {
#if FASTWAKE_X86_SIMD
    case SimdIsa::Avx512: avx512::prepare_all(kernel, s, p); return;
    case SimdIsa::Avx2: avx2::prepare_all(kernel, s, p); return;
#endif
    default: portable::prepare_all(kernel, s, p); return;
  }
}

}  // namespace

bool P2pSources::fits(const SegmentKernel& kernel, SimdIsa with) const {
  return isa == with && model == kernel.model && (model != CoreModel::Vatistas || vatistas_n == kernel.vatistas_n);
}

void P2pSources::prepare(const SegmentKernel& kernel, const Segments& s, SimdIsa with) {
  check_isa(with);
  isa = with;
  model = kernel.model;
  vatistas_n = kernel.vatistas_n;
  const size_t n = s.size();
  for (auto* a : {&r0x, &r0y, &r0z, &core, &thr, &g}) a->resize(n);
  // Chunks of 4096 segments (≈ 10 µs each): enough to share out, few enough to cost nothing.
  constexpr size_t kPart = 4096;
  const long parts = static_cast<long>((n + kPart - 1) / kPart);
#pragma omp parallel for schedule(static) if (parts > 1)
  for (long k = 0; k < parts; ++k) {
    const size_t b = static_cast<size_t>(k) * kPart;
    prepare_range(with, kernel, SegmentRange::of(s, b, std::min(n, b + kPart)), *this);
  }
}

void p2p_block(SimdIsa isa, const SegmentKernel& kernel, const SegmentRange& s, const double* tx, const double* ty,
               const double* tz, double* u, double* v, double* w) {
  dispatch(isa, kernel, OneRange{s, 1}, tx, ty, tz, u, v, w);
}

void p2p_block(SimdIsa isa, const SegmentKernel& kernel, const SegmentRanges& s, const double* tx, const double* ty,
               const double* tz, double* u, double* v, double* w) {
  dispatch(isa, kernel, s, tx, ty, tz, u, v, w);
}

void p2p_block(const SegmentKernel& kernel, const SegmentRange& s, const double* tx, const double* ty,
               const double* tz, double* u, double* v, double* w) {
  dispatch(p2p_isa(), kernel, OneRange{s, 1}, tx, ty, tz, u, v, w);
}

void p2p_block(const SegmentKernel& kernel, const SegmentRanges& s, const double* tx, const double* ty,
               const double* tz, double* u, double* v, double* w) {
  dispatch(p2p_isa(), kernel, s, tx, ty, tz, u, v, w);
}

void p2p_block_wide(SimdIsa isa, const SegmentKernel& kernel, const SegmentRange& s, const double* tx, const double* ty,
                    const double* tz, double* u, double* v, double* w) {
  dispatch<kWideBlock>(isa, kernel, OneRange{s, 1}, tx, ty, tz, u, v, w);
}

void p2p_block_wide(const SegmentKernel& kernel, const SegmentRange& s, const double* tx, const double* ty,
                    const double* tz, double* u, double* v, double* w) {
  dispatch<kWideBlock>(p2p_isa(), kernel, OneRange{s, 1}, tx, ty, tz, u, v, w);
}

}  // namespace fastwake
