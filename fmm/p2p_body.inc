// The P2P source loop, written once against a small set of lane operations and included by
// fmm/p2p.cpp inside one namespace per instruction set (portable, AVX2, AVX-512), each under its own
// `#pragma GCC target`. Not a header: it expects the including namespace to define
//   V, Mask, kLanes (doubles per V), kRsqrt (true: division-free form with rsqrt),
//   load, store, bcast, add, sub, mul, fmadd (a·b+c), fmsub (a·b−c), keep_fmsub (k ? a·b−c : 0),
//   vmax, vsqrt, vdiv, rsqrt, keep_mask, and_not_less, keep, den_general, and FASTWAKE_LANE_LOOP.
//
// Law (core/vortex.hpp): u = Γ/(4π) (r1×r2)/D · r0·(r1/|r1| − r2/|r2|), zero on the segment's line.
// The arithmetic follows segment_velocity step by step (same r1, r2, r0, same cross and dot
// products, same zero mask), so the portable instance gives the reference's bits; the SIMD
// instances fuse multiply-adds and, with kRsqrt, replace the square roots and the division by
//   f = d1'·rsqrt(|r1|²·D²) − d2'·rsqrt(|r2|²·D²),   d1' = r0'·r1, d2' = r0'·r2,  r0' = Γ/(4π)·r0,
// two refined reciprocal square roots per interaction instead of three (1/|r1|, 1/|r2|, 1/D), with
// Γ/(4π) folded into r0 once per source and the zero mask folded into the last fused operation.
// D² is c2² + (rc|r0|)⁴ for Vatistas n = 2, and the square of D for the other models. The products
// |r|²·D² grow like |r|⁶|r0|⁴ far away (the reference's D² like |r|⁴|r0|⁴): finite for coordinates
// up to ≈ 10³⁰ segment lengths.

// Per-source quantities of one chunk of sources, made once per chunk and block of targets when the
// range has no prepared ones (P2pSources).
struct SourceChunk {
  alignas(64) double r0x[kChunk];   // b − a; with kRsqrt Γ/(4π)·(b − a)
  alignas(64) double r0y[kChunk];
  alignas(64) double r0z[kChunk];
  alignas(64) double core[kChunk];  // (rc|r0|)⁴ for Vatistas n = 2, (rc|r0|)^(2n) general n, else (rc|r0|)²
  alignas(64) double thr[kChunk];   // on-line threshold 1e-20·|r0|⁴ (c2 at or below it: zero); ∞ if r0 = 0
  alignas(64) double g[kChunk];     // Γ/(4π) (not read with kRsqrt)
};

// Where one chunk's per-source quantities are (a SourceChunk, or a P2pSources' arrays).
struct Terms {
  double *r0x, *r0y, *r0z, *core, *thr, *g;
  static Terms of(SourceChunk& c) { return {c.r0x, c.r0y, c.r0z, c.core, c.thr, c.g}; }
  static Terms of(P2pSources& p, size_t first) {
    return {p.r0x.data() + first, p.r0y.data() + first, p.r0z.data() + first,
            p.core.data() + first, p.thr.data() + first, p.g.data() + first};
  }
};

// The quantities of sources [j0, j0 + m) of s into t[0 .. m).
template <CoreModel M, int N>
inline void prepare(const SegmentRange& s, long j0, int m, int n, const Terms& t) {
  const double *ax = s.ax + j0, *ay = s.ay + j0, *az = s.az + j0, *bx = s.bx + j0, *by = s.by + j0,
               *bz = s.bz + j0, *gm = s.gamma + j0, *rc = s.rc + j0;
  double *__restrict tr0x = t.r0x, *__restrict tr0y = t.r0y, *__restrict tr0z = t.r0z,
         *__restrict tcore = t.core, *__restrict tthr = t.thr, *__restrict tg = t.g;
#pragma omp simd
  for (int j = 0; j < m; ++j) {
    const double r0x = bx[j] - ax[j], r0y = by[j] - ay[j], r0z = bz[j] - az[j];
    const double l2 = r0x * r0x + r0y * r0y + r0z * r0z;
    const double core2 = rc[j] * rc[j] * l2;
    const double g = gm[j] * (0.25 / kPi);
    const double scale = kRsqrt ? g : 1.0;
    tr0x[j] = scale * r0x;
    tr0y[j] = scale * r0y;
    tr0z[j] = scale * r0z;
    if constexpr (M == CoreModel::Vatistas && N == 2) tcore[j] = core2 * core2;
    else tcore[j] = core2;
    tthr[j] = l2 > 0.0 ? 1e-20 * l2 * l2 : kInf;  // zero length: zero (r1×r1 need not be 0 with FMA)
    tg[j] = g;
  }
  if constexpr (M == CoreModel::Vatistas && N == 0)
    for (int j = 0; j < m; ++j) tcore[j] = std::pow(tcore[j], n);
}

// One source against one vector of targets: adds to (u, v, w).
template <CoreModel M, int N>
FASTWAKE_INLINE void interact(V px, V py, V pz, V ax, V ay, V az, V bx, V by, V bz, V r0x, V r0y, V r0z, V core, V thr,
                     V g, int n, V& u, V& v, V& w) {
  const V r1x = sub(px, ax), r1y = sub(py, ay), r1z = sub(pz, az);
  const V r2x = sub(px, bx), r2y = sub(py, by), r2z = sub(pz, bz);
  const V cx = fmsub(r1y, r2z, mul(r1z, r2y));
  const V cy = fmsub(r1z, r2x, mul(r1x, r2z));
  const V cz = fmsub(r1x, r2y, mul(r1y, r2x));
  const V c2 = fmadd(cz, cz, fmadd(cy, cy, mul(cx, cx)));
  const V s1 = fmadd(r1z, r1z, fmadd(r1y, r1y, mul(r1x, r1x)));
  const V s2 = fmadd(r2z, r2z, fmadd(r2y, r2y, mul(r2x, r2x)));
  const V d1 = fmadd(r0z, r1z, fmadd(r0y, r1y, mul(r0x, r1x)));
  const V d2 = fmadd(r0z, r2z, fmadd(r0y, r2y, mul(r0x, r2x)));
  // Zero where segment_velocity gives zero: on the line (c2 ≤ 1e-20|r0|⁴), which includes the end
  // points (r1 = 0 or r2 = 0 makes every product in c exactly 0, fused or not) and zero-length
  // segments (threshold ∞); cut-off: inside the core. The reference also tests |r1| = 0 and |r2| = 0;
  // those imply c2 ≤ threshold here (|r1×r2| ≤ |r1||r2|, also when |r1|² underflows), so the test is
  // one comparison. NaN is not masked, so it still propagates.
  Mask k = keep_mask(c2, thr);
  if constexpr (M == CoreModel::CutOff) k = and_not_less(k, c2, core);
  V f;
  if constexpr (kRsqrt) {
    V dsq;  // D²
    if constexpr (M == CoreModel::Vatistas && N == 2) dsq = fmadd(c2, c2, core);
    else {
      V den = c2;
      if constexpr (M == CoreModel::Vatistas && N == 1) den = add(c2, core);
      else if constexpr (M == CoreModel::Vatistas) den = den_general(c2, core, n);
      else if constexpr (M == CoreModel::Rankine) den = vmax(c2, core);
      dsq = mul(den, den);
    }
    f = keep_fmsub(k, d1, rsqrt(mul(s1, dsq)), mul(d2, rsqrt(mul(s2, dsq))));
  } else {
    const V n1 = vsqrt(s1), n2 = vsqrt(s2);
    V den = c2;
    if constexpr (M == CoreModel::Vatistas && N == 2) den = vsqrt(fmadd(c2, c2, core));
    else if constexpr (M == CoreModel::Vatistas && N == 1) den = add(c2, core);
    else if constexpr (M == CoreModel::Vatistas) den = den_general(c2, core, n);
    else if constexpr (M == CoreModel::Rankine) den = vmax(c2, core);
    const V dot = fmsub(d1, n2, mul(d2, n1));
    f = keep(k, vdiv(mul(g, dot), mul(mul(n1, n2), den)));
  }
  u = fmadd(f, cx, u);
  v = fmadd(f, cy, v);
  w = fmadd(f, cz, w);
}

// Ranges: `count` and operator[](int) giving a SegmentRange (SegmentRanges, or OneRange in p2p.cpp).
// T targets (kTargetBlock, or kWideBlock for direct summation): every lane runs the same operations
// in the same order whatever T is, so T changes the time, not the bits.
template <CoreModel M, int N, int T, class Ranges>
void block_sum(const Ranges& ranges, const double* tx, const double* ty, const double* tz, int n, double* u,
               double* v, double* w) {
  constexpr int kVecs = T / kLanes;
  V px[kVecs], py[kVecs], pz[kVecs], uu[kVecs], vv[kVecs], ww[kVecs];
  for (int h = 0; h < kVecs; ++h) {
    px[h] = load(tx + h * kLanes);
    py[h] = load(ty + h * kLanes);
    pz[h] = load(tz + h * kLanes);
    uu[h] = load(u + h * kLanes);
    vv[h] = load(v + h * kLanes);
    ww[h] = load(w + h * kLanes);
  }
  SourceChunk c;
  for (int r = 0; r < ranges.count; ++r) {
    const SegmentRange s = ranges[r];
    // Prepared quantities: the whole range at once (in steps of 2³⁰ for the int count); otherwise
    // chunk by chunk into c.
    const long step = s.prepared ? 1L << 30 : kChunk;
    for (long j0 = 0; j0 < s.count; j0 += step) {
      const int m = static_cast<int>(s.count - j0 < step ? s.count - j0 : step);
      const double *r0xs, *r0ys, *r0zs, *cores, *thrs, *gs;
      if (s.prepared) {
        const size_t f = s.first + static_cast<size_t>(j0);
        const P2pSources& p = *s.prepared;
        r0xs = p.r0x.data() + f, r0ys = p.r0y.data() + f, r0zs = p.r0z.data() + f;
        cores = p.core.data() + f, thrs = p.thr.data() + f, gs = p.g.data() + f;
      } else {
        prepare<M, N>(s, j0, m, n, Terms::of(c));
        r0xs = c.r0x, r0ys = c.r0y, r0zs = c.r0z, cores = c.core, thrs = c.thr, gs = c.g;
      }
      const double *ax = s.ax + j0, *ay = s.ay + j0, *az = s.az + j0, *bx = s.bx + j0, *by = s.by + j0,
                   *bz = s.bz + j0;
#pragma GCC unroll 2
      for (int j = 0; j < m; ++j) {
        const V sax = bcast(ax[j]), say = bcast(ay[j]), saz = bcast(az[j]);
        const V sbx = bcast(bx[j]), sby = bcast(by[j]), sbz = bcast(bz[j]);
        const V r0x = bcast(r0xs[j]), r0y = bcast(r0ys[j]), r0z = bcast(r0zs[j]);
        const V core = bcast(cores[j]), thr = bcast(thrs[j]), g = bcast(gs[j]);
        FASTWAKE_LANE_LOOP
        for (int h = 0; h < kVecs; ++h)
          interact<M, N>(px[h], py[h], pz[h], sax, say, saz, sbx, sby, sbz, r0x, r0y, r0z, core, thr, g, n, uu[h],
                         vv[h], ww[h]);
      }
    }
  }
  for (int h = 0; h < kVecs; ++h) {
    store(u + h * kLanes, uu[h]);
    store(v + h * kLanes, vv[h]);
    store(w + h * kLanes, ww[h]);
  }
}

// The kernel's core model picks the instance.
template <int T, class Ranges>
void run(const SegmentKernel& kernel, const Ranges& s, const double* tx, const double* ty, const double* tz, double* u,
         double* v, double* w) {
  const int n = kernel.vatistas_n;
  switch (kernel.model) {
    case CoreModel::Singular: block_sum<CoreModel::Singular, 0, T>(s, tx, ty, tz, n, u, v, w); return;
    case CoreModel::Rankine: block_sum<CoreModel::Rankine, 0, T>(s, tx, ty, tz, n, u, v, w); return;
    case CoreModel::CutOff: block_sum<CoreModel::CutOff, 0, T>(s, tx, ty, tz, n, u, v, w); return;
    case CoreModel::Vatistas:
      if (n == 2) block_sum<CoreModel::Vatistas, 2, T>(s, tx, ty, tz, n, u, v, w);
      else if (n == 1) block_sum<CoreModel::Vatistas, 1, T>(s, tx, ty, tz, n, u, v, w);
      else block_sum<CoreModel::Vatistas, 0, T>(s, tx, ty, tz, n, u, v, w);
      return;
  }
}

// The quantities of every segment of s into p's arrays (sized by the caller), for this instance.
inline void prepare_all(const SegmentKernel& kernel, const SegmentRange& s, P2pSources& p) {
  const int n = kernel.vatistas_n;
  const Terms t = Terms::of(p, s.first);
  const int m = static_cast<int>(s.count);
  switch (kernel.model) {
    case CoreModel::Singular: prepare<CoreModel::Singular, 0>(s, 0, m, n, t); return;
    case CoreModel::Rankine: prepare<CoreModel::Rankine, 0>(s, 0, m, n, t); return;
    case CoreModel::CutOff: prepare<CoreModel::CutOff, 0>(s, 0, m, n, t); return;
    case CoreModel::Vatistas:
      if (n == 2) prepare<CoreModel::Vatistas, 2>(s, 0, m, n, t);
      else if (n == 1) prepare<CoreModel::Vatistas, 1>(s, 0, m, n, t);
      else prepare<CoreModel::Vatistas, 0>(s, 0, m, n, t);
      return;
  }
}
