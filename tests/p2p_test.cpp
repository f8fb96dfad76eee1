// Tests of the P2P block kernel (fmm/p2p.hpp) against the scalar reference of the law,
// SegmentKernel::velocity (core/vortex.hpp), for every instruction set this CPU runs and every core
// model: random pairs (many inside cores), points inside cores, on the segment's line, at end
// points, zero-length segments and targets 10⁶ segment lengths away; long source ranges (several
// chunks) summed in order; lane independence. Fixed seeds.
//
// The bound. The SIMD instances compute the same quantities as the reference (r1, r2 and r0 bit for
// bit; the cross and dot products with fused multiply-adds; 1/√ and 1/x by refined approximations
// of ≈ 1 ulp), so they differ from it by a few roundings of each intermediate, amplified by the
// pair's own condition number:
//   κc = |r1||r2| / |r1×r2|   (the cross product loses digits near the segment's line),
//   κt = (|d1|/|r1| + |d2|/|r2|) / |d1/|r1| − d2/|r2||,  d = r0·r   (the difference cancels far away).
// Each intermediate carries ≈ one rounding (ε/2) per operation, and the refined 1/√ and 1/x of the
// AVX-512 instance ≈ 1 ulp (fmm/p2p.cpp); the cross product's error is amplified by κc and the
// difference's by κt, in the reference as in the fast kernel. We require
//   |u_fast − u_ref| ≤ 4 ε (1 + κc + κt) |u_ref|,   ε = 2⁻⁵²,
// i.e. a few ulp for well-conditioned pairs (κc, κt ≥ 1, typically a few); measured worst ratios
// are ≈ 1.1 for AVX-512 and ≈ 1.0 for AVX2 (printed by the test), so the bound has a margin of ≈ 4. Where the
// reference gives exactly zero (on the line, end points, zero length, inside a cut-off core) the
// fast kernel must give exactly zero. The portable instance repeats the reference's operations, so
// it must equal it bit for bit.
#include "fmm/p2p.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace fastwake {
namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();
constexpr double kBoundFactor = 4.0;

SegmentKernel make_kernel(CoreModel model, int n = 2) {
  SegmentKernel k;
  k.model = model;
  k.vatistas_n = n;
  return k;
}

std::vector<SegmentKernel> all_kernels() {
  return {make_kernel(CoreModel::Singular), make_kernel(CoreModel::Vatistas, 1),
          make_kernel(CoreModel::Vatistas, 2), make_kernel(CoreModel::Vatistas, 3),
          make_kernel(CoreModel::Rankine),  make_kernel(CoreModel::CutOff)};
}

std::vector<SimdIsa> available_isas() {
  std::vector<SimdIsa> isas;
  for (SimdIsa isa : {SimdIsa::Portable, SimdIsa::Avx2, SimdIsa::Avx512})
    if (p2p_isa_available(isa)) isas.push_back(isa);
  return isas;
}

std::string label(SimdIsa isa, const SegmentKernel& k) {
  std::string s(to_string(isa));
  s.append(" ");
  s.append(to_string(k.model));
  if (k.model == CoreModel::Vatistas) {
    s.append(" n=");
    s.append(std::to_string(k.vatistas_n));
  }
  return s;
}

struct Pair {
  Vec3 x, a, b;
  double gamma, rc;
};

// κc + κt of the pair (see the file comment), evaluated in double: it only scales the tolerance.
double condition(const Pair& p) {
  const Vec3 r1 = p.x - p.a, r2 = p.x - p.b, r0 = p.b - p.a;
  const double n1 = r1.norm(), n2 = r2.norm(), c = r1.cross(r2).norm();
  const double t1 = r0.dot(r1) / n1, t2 = r0.dot(r2) / n2;
  const double kc = n1 * n2 / c, kt = (std::abs(t1) + std::abs(t2)) / std::abs(t1 - t2);
  return std::isfinite(kc + kt) ? kc + kt : std::numeric_limits<double>::infinity();
}

// Evaluates each pair through p2p_block with `isa`: its segment alone, its target in lane 0 and the
// next pairs' targets in the other lanes (so lanes see mixed cases: zeros next to non-zeros).
std::vector<Vec3> fast_velocities(SimdIsa isa, const SegmentKernel& k, const std::vector<Pair>& pairs) {
  std::vector<Vec3> out(pairs.size());
  for (size_t i = 0; i < pairs.size(); ++i) {
    Segments s;
    s.resize(1);
    s.set(0, pairs[i].a, pairs[i].b, pairs[i].gamma, pairs[i].rc);
    alignas(64) double tx[kTargetBlock], ty[kTargetBlock], tz[kTargetBlock];
    alignas(64) double u[kTargetBlock] = {}, v[kTargetBlock] = {}, w[kTargetBlock] = {};
    for (int t = 0; t < kTargetBlock; ++t) {
      const Vec3& x = pairs[(i + size_t(t)) % pairs.size()].x;
      tx[t] = x.x();
      ty[t] = x.y();
      tz[t] = x.z();
    }
    p2p_block(isa, k, SegmentRange::of(s, 0, 1), tx, ty, tz, u, v, w);
    out[i] = Vec3(u[0], v[0], w[0]);
  }
  return out;
}

struct Worst {
  double ratio = 0;  // largest |Δu| / (ε (1 + κ) |u_ref|)
};

// Checks every pair of `pairs` for every instruction set and kernel against the reference.
void expect_matches_reference(const std::vector<Pair>& pairs, const std::string& what) {
  for (SimdIsa isa : available_isas()) {
    for (const SegmentKernel& k : all_kernels()) {
      const std::vector<Vec3> fast = fast_velocities(isa, k, pairs);
      Worst worst;
      for (size_t i = 0; i < pairs.size(); ++i) {
        const Pair& p = pairs[i];
        const Vec3 ref = k.velocity(p.x, p.a, p.b, p.gamma, p.rc);
        ASSERT_TRUE(fast[i].allFinite()) << label(isa, k) << " " << what << " pair " << i;
        if (isa == SimdIsa::Portable) {
          EXPECT_EQ(fast[i], ref) << label(isa, k) << " " << what << " pair " << i << ": " << fast[i].transpose()
                                  << " vs " << ref.transpose();
          continue;
        }
        if (ref == Vec3::Zero()) {
          EXPECT_EQ(fast[i], Vec3::Zero()) << label(isa, k) << " " << what << " pair " << i;
          continue;
        }
        const double kappa = condition(p);
        const double err = (fast[i] - ref).norm(), scale = kEps * (1 + kappa) * ref.norm();
        worst.ratio = std::max(worst.ratio, err / scale);
        EXPECT_LE(err, kBoundFactor * scale) << label(isa, k) << " " << what << " pair " << i << " kappa=" << kappa
                                             << ": " << fast[i].transpose() << " vs " << ref.transpose();
      }
      if (isa != SimdIsa::Portable)
        std::printf("[ bound    ] %-22s %-14s worst |du|/(eps(1+kappa)|u|) = %.2f (limit %.0f)\n",
                    label(isa, k).c_str(), what.c_str(), worst.ratio, kBoundFactor);
    }
  }
}

Vec3 random_unit(std::mt19937& rng) {
  std::normal_distribution<double> N(0.0, 1.0);
  return Vec3(N(rng), N(rng), N(rng)).normalized();
}

TEST(P2pBlock, DetectedInstructionSetIsAvailable) {
  EXPECT_TRUE(p2p_isa_available(p2p_isa()));
  EXPECT_TRUE(p2p_isa_available(SimdIsa::Portable));
  std::printf("[ isa      ] p2p_block uses %s\n", std::string(to_string(p2p_isa())).c_str());
}

TEST(P2pBlock, RandomPairsMatchTheScalarReference) {
  std::mt19937 rng(20240611);
  std::uniform_real_distribution<double> U(-1.0, 1.0), R(0.0, 0.3), G(-2.0, 2.0);
  std::vector<Pair> pairs;
  for (int i = 0; i < 2000; ++i)
    pairs.push_back({Vec3(U(rng), U(rng), U(rng)), Vec3(U(rng), U(rng), U(rng)), Vec3(U(rng), U(rng), U(rng)), G(rng),
                     i % 10 == 0 ? 0.0 : R(rng)});
  expect_matches_reference(pairs, "random");
}

// Targets at distance h = rc·{0.01, 0.3, 1, 3} from the segment's line, beside it and beyond its ends.
TEST(P2pBlock, TargetsInsideCoresMatchTheScalarReference) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-1.0, 1.0), S(-0.5, 1.5), G(-2.0, 2.0);
  std::vector<Pair> pairs;
  for (int i = 0; i < 400; ++i) {
    const Vec3 a(U(rng), U(rng), U(rng)), b = a + (0.05 + 0.5 * std::abs(U(rng))) * random_unit(rng);
    const double rc = 0.02;
    const Vec3 perp = (b - a).cross(random_unit(rng)).normalized();
    const double h = rc * std::array<double, 4>{0.01, 0.3, 1.0, 3.0}[size_t(i % 4)];
    pairs.push_back({a + S(rng) * (b - a) + h * perp, a, b, G(rng), rc});
  }
  expect_matches_reference(pairs, "inside cores");
}

// On the line (inside, beyond either end), exactly at the end points, zero-length segments: the
// reference gives exactly zero, so must every instance (and nothing may be NaN).
TEST(P2pBlock, ZeroOnTheLineAtEndPointsAndForZeroLength) {
  std::mt19937 rng(99);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  std::vector<Pair> pairs;
  for (int i = 0; i < 50; ++i) {
    const Vec3 a(U(rng), U(rng), U(rng)), b(U(rng), U(rng), U(rng));
    for (double s : {-2.0, -0.5, 0.0, 0.25, 0.5, 1.0, 1.5, 3.0}) pairs.push_back({a + s * (b - a), a, b, 1.3, 0.05});
    pairs.push_back({a, a, b, 1.3, 0.0});
    pairs.push_back({b, a, b, 1.3, 0.1});
    pairs.push_back({Vec3(U(rng), U(rng), U(rng)), a, a, 1.3, 0.05});  // zero length
    pairs.push_back({a, a, a, 1.3, 0.05});
  }
  for (const SegmentKernel& k : all_kernels())
    for (const Pair& p : pairs) ASSERT_EQ(k.velocity(p.x, p.a, p.b, p.gamma, p.rc), Vec3::Zero()) << "test setup";
  expect_matches_reference(pairs, "on the line");
}

// Targets 10⁶ segment lengths away: the difference r0·(r1/|r1| − r2/|r2|) cancels ~6 digits in
// both forms (κt ≈ 10⁶); the bound scales with it. Also a few lengths away (κ moderate).
TEST(P2pBlock, FarTargetsMatchTheScalarReference) {
  std::mt19937 rng(4242);
  std::uniform_real_distribution<double> U(-1.0, 1.0), G(-2.0, 2.0);
  std::vector<Pair> pairs;
  for (int i = 0; i < 500; ++i) {
    const double len = 0.1;
    const Vec3 a(U(rng), U(rng), U(rng)), b = a + len * random_unit(rng);
    const double dist = len * (i % 2 == 0 ? 1e6 : 5.0);
    pairs.push_back({a + dist * random_unit(rng), a, b, G(rng), 1e-3});
  }
  expect_matches_reference(pairs, "far");
}

// A block's N target coordinates, drawn from U (x, y, z for each target in turn); put() moves one
// lane onto a given point (an end point, in the tests below).
template <int N>
struct BlockTargets {
  alignas(64) double x[N], y[N], z[N];
  BlockTargets(std::mt19937& rng, std::uniform_real_distribution<double>& U) {
    for (int t = 0; t < N; ++t) {
      x[t] = U(rng);
      y[t] = U(rng);
      z[t] = U(rng);
    }
  }
  void put(int lane, double px, double py, double pz) {
    x[lane] = px;
    y[lane] = py;
    z[lane] = pz;
  }
};

// A long range (several source chunks, zero-length segments and end-point hits among them) summed
// into non-zero initial values: each target's sum matches the in-order sum of the reference to the
// bound summed over the sources, and the initial values are added to, not overwritten.
TEST(P2pBlock, LongRangesAccumulateInSourceOrder) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> U(0.0, 1.0), G(-2.0, 2.0), R(0.0, 0.05);
  const size_t ns = 1000;  // > 3 chunks of 256
  Segments s;
  s.resize(ns);
  for (size_t j = 0; j < ns; ++j) {
    const Vec3 a(U(rng), U(rng), U(rng));
    const Vec3 b = j % 97 == 0 ? a : Vec3(a + 0.2 * random_unit(rng));
    s.set(j, a, b, G(rng), R(rng));
  }
  BlockTargets<kTargetBlock> targets(rng, U);
  targets.put(3, s.ax[300], s.ay[300], s.az[300]);  // on an end point of a segment in the second chunk
  double *tx = targets.x, *ty = targets.y, *tz = targets.z;
  const Vec3 start(0.5, -0.25, 2.0);
  for (SimdIsa isa : available_isas()) {
    for (const SegmentKernel& k : all_kernels()) {
      alignas(64) double u[kTargetBlock], v[kTargetBlock], w[kTargetBlock];
      std::fill(u, u + kTargetBlock, start.x());
      std::fill(v, v + kTargetBlock, start.y());
      std::fill(w, w + kTargetBlock, start.z());
      p2p_block(isa, k, SegmentRange::of(s, 0, ns), tx, ty, tz, u, v, w);
      for (int t = 0; t < kTargetBlock; ++t) {
        const Vec3 x(tx[t], ty[t], tz[t]);
        Vec3 ref = start;
        double tol = kEps * start.norm();
        for (size_t j = 0; j < ns; ++j) {
          const Pair p{x, Vec3(s.ax[j], s.ay[j], s.az[j]), Vec3(s.bx[j], s.by[j], s.bz[j]), s.gamma[j], s.rc[j]};
          const Vec3 uj = k.velocity(p.x, p.a, p.b, p.gamma, p.rc);
          ref += uj;
          // Per pair the bound of the file comment, plus one rounding of the running sum.
          if (uj != Vec3::Zero()) tol += kEps * (kBoundFactor * (1 + condition(p)) * uj.norm() + ref.norm());
        }
        const Vec3 got(u[t], v[t], w[t]);
        if (isa == SimdIsa::Portable) {
          EXPECT_EQ(got, ref) << label(isa, k) << " target " << t;
        } else {
          EXPECT_LE((got - ref).norm(), tol) << label(isa, k) << " target " << t << ": " << got.transpose() << " vs "
                                             << ref.transpose();
        }
      }
    }
  }
}

// Two sets of block sums (u, v, w and ru, rv, rw) started from the same values, for bit-for-bit
// comparisons of two ways of summing the same sources.
template <int N>
struct TwinSums {
  alignas(64) double u[N], v[N], w[N], ru[N], rv[N], rw[N];
  TwinSums() {
    for (int t = 0; t < N; ++t) {
      u[t] = ru[t] = 0.1 * t;
      v[t] = rv[t] = -0.2;
      w[t] = rw[t] = 0.3;
    }
  }
  void expect_equal(const std::string& what) const {
    for (int t = 0; t < N; ++t) {
      EXPECT_EQ(u[t], ru[t]) << what << " target " << t;
      EXPECT_EQ(v[t], rv[t]) << what << " target " << t;
      EXPECT_EQ(w[t], rw[t]) << what << " target " << t;
    }
  }
};

// A list of ranges (the fast evaluators' gathered near cells) sums exactly as one call per range in
// list order: out of order, overlapping, empty, one segment, and longer than a chunk of 256.
TEST(P2pBlock, RangeListsSumLikeOneCallPerRange) {
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> U(0.0, 1.0), R(0.0, 0.05);
  Segments s;
  s.resize(700);
  for (size_t j = 0; j < s.size(); ++j) {
    const Vec3 a(U(rng), U(rng), U(rng));
    s.set(j, a, a + 0.2 * random_unit(rng), U(rng) - 0.5, R(rng));
  }
  const std::vector<int> begin = {40, 0, 13, 13, 300, 5, 699, 2};
  const std::vector<int> end = {52, 7, 13, 14, 620, 45, 700, 3};
  BlockTargets<kTargetBlock> targets(rng, U);
  targets.put(5, s.bx[41], s.by[41], s.bz[41]);  // on an end point of a listed segment
  double *tx = targets.x, *ty = targets.y, *tz = targets.z;
  for (SimdIsa isa : available_isas()) {
    for (const SegmentKernel& k : all_kernels()) {
      TwinSums<kTargetBlock> sums;
      p2p_block(isa, k, SegmentRanges{&s, begin.data(), end.data(), static_cast<int>(begin.size())}, tx, ty, tz,
                sums.u, sums.v, sums.w);
      for (size_t r = 0; r < begin.size(); ++r)
        p2p_block(isa, k, SegmentRange::of(s, static_cast<size_t>(begin[r]), static_cast<size_t>(end[r])), tx, ty, tz,
                  sums.ru, sums.rv, sums.rw);
      sums.expect_equal(label(isa, k));
      // The list added something (so the comparison is not between two untouched blocks).
      EXPECT_NE(sums.u[0], 0.0) << label(isa, k);
    }
  }
}

// The wide block (direct summation's) is two ordinary blocks side by side, bit for bit: every
// instruction set and core model, over more than one chunk of sources, with an end-point target
// and a zero-length segment.
TEST(P2pBlock, WideBlockSumsLikeTwoBlocks) {
  std::mt19937 rng(53);
  std::uniform_real_distribution<double> U(0.0, 1.0), R(0.0, 0.05);
  Segments s;
  s.resize(600);
  for (size_t j = 0; j < s.size(); ++j) {
    const Vec3 a(U(rng), U(rng), U(rng));
    s.set(j, a, j == 77 ? a : Vec3(a + 0.2 * random_unit(rng)), U(rng) - 0.5, R(rng));
  }
  BlockTargets<kWideBlock> targets(rng, U);
  targets.put(11, s.ax[400], s.ay[400], s.az[400]);  // on an end point, in the second half
  double *tx = targets.x, *ty = targets.y, *tz = targets.z;
  const SegmentRange all = SegmentRange::of(s, 0, s.size());
  for (SimdIsa isa : available_isas()) {
    for (const SegmentKernel& k : all_kernels()) {
      TwinSums<kWideBlock> sums;
      p2p_block_wide(isa, k, all, tx, ty, tz, sums.u, sums.v, sums.w);
      for (int h = 0; h < kWideBlock; h += kTargetBlock)
        p2p_block(isa, k, all, tx + h, ty + h, tz + h, sums.ru + h, sums.rv + h, sums.rw + h);
      sums.expect_equal(label(isa, k));
      EXPECT_NE(sums.u[0], 0.0) << label(isa, k);
    }
  }
}

// Prepared per-segment quantities (P2pSources) give the same bits as the kernel's own per-chunk
// preparation: every instruction set and core model, for a single range, a list of ranges (out of
// order, longer than a chunk of 256, empty) and the wide block, with an end-point target and a
// zero-length segment. Quantities made for another kernel, instruction set or set of segments are
// refused.
TEST(P2pBlock, PreparedSourcesSumLikeTheKernelsOwnPreparation) {
  std::mt19937 rng(61);
  std::uniform_real_distribution<double> U(0.0, 1.0), R(0.0, 0.05);
  Segments s;
  s.resize(9000);  // more than two of P2pSources::prepare's parts
  for (size_t j = 0; j < s.size(); ++j) {
    const Vec3 a(U(rng), U(rng), U(rng));
    s.set(j, a, j == 4100 ? a : Vec3(a + 0.2 * random_unit(rng)), U(rng) - 0.5, R(rng));
  }
  const std::vector<int> begin = {4000, 0, 13, 13, 8700, 5, 8999};
  const std::vector<int> end = {4400, 7, 13, 14, 9000, 45, 9000};
  BlockTargets<kWideBlock> targets(rng, U);
  targets.put(3, s.bx[4200], s.by[4200], s.bz[4200]);  // on an end point of a listed segment
  double *tx = targets.x, *ty = targets.y, *tz = targets.z;
  P2pSources prepared;
  for (SimdIsa isa : available_isas()) {
    for (const SegmentKernel& k : all_kernels()) {
      prepared.prepare(k, s, isa);
      ASSERT_EQ(prepared.size(), s.size());
      ASSERT_TRUE(prepared.fits(k, isa));
      {
        TwinSums<kTargetBlock> sums;
        p2p_block(isa, k, SegmentRange::of(s, 4000, 4400, &prepared), tx, ty, tz, sums.u, sums.v, sums.w);
        p2p_block(isa, k, SegmentRange::of(s, 4000, 4400), tx, ty, tz, sums.ru, sums.rv, sums.rw);
        sums.expect_equal(label(isa, k) + " range");
        EXPECT_NE(sums.u[0], 0.0) << label(isa, k);
      }
      {
        const int n = static_cast<int>(begin.size());
        TwinSums<kTargetBlock> sums;
        p2p_block(isa, k, SegmentRanges{&s, begin.data(), end.data(), n, &prepared}, tx, ty, tz, sums.u, sums.v,
                  sums.w);
        p2p_block(isa, k, SegmentRanges{&s, begin.data(), end.data(), n}, tx, ty, tz, sums.ru, sums.rv, sums.rw);
        sums.expect_equal(label(isa, k) + " ranges");
      }
      {
        TwinSums<kWideBlock> sums;
        p2p_block_wide(isa, k, SegmentRange::of(s, 0, s.size(), &prepared), tx, ty, tz, sums.u, sums.v, sums.w);
        p2p_block_wide(isa, k, SegmentRange::of(s, 0, s.size()), tx, ty, tz, sums.ru, sums.rv, sums.rw);
        sums.expect_equal(label(isa, k) + " wide");
      }
    }
  }
  // The prepared quantities are what the kernel reads: with every on-line threshold at ∞ (every
  // pair on its segment's line) the prepared path adds nothing, the kernel's own path does.
  for (SimdIsa isa : available_isas()) {
    const SegmentKernel k = make_kernel(CoreModel::Vatistas, 2);
    prepared.prepare(k, s, isa);
    std::fill(prepared.thr.begin(), prepared.thr.end(), std::numeric_limits<double>::infinity());
    TwinSums<kTargetBlock> sums;
    p2p_block(isa, k, SegmentRange::of(s, 0, 600, &prepared), tx, ty, tz, sums.u, sums.v, sums.w);
    p2p_block(isa, k, SegmentRange::of(s, 0, 600), tx, ty, tz, sums.ru, sums.rv, sums.rw);
    for (int t = 0; t < kTargetBlock; ++t) {
      EXPECT_EQ(sums.u[t], 0.1 * t) << label(isa, k);
      EXPECT_NE(sums.ru[t], 0.1 * t) << label(isa, k);
    }
  }
  // Made for Vatistas n = 2, used with n = 3 or another core model, or another instruction set.
  prepared.prepare(make_kernel(CoreModel::Vatistas, 2), s, SimdIsa::Portable);
  alignas(64) double u[kTargetBlock] = {}, v[kTargetBlock] = {}, w[kTargetBlock] = {};
  const SegmentRange r = SegmentRange::of(s, 0, 10, &prepared);
  EXPECT_THROW(p2p_block(SimdIsa::Portable, make_kernel(CoreModel::Vatistas, 3), r, tx, ty, tz, u, v, w),
               std::invalid_argument);
  EXPECT_THROW(p2p_block(SimdIsa::Portable, make_kernel(CoreModel::Rankine), r, tx, ty, tz, u, v, w),
               std::invalid_argument);
  for (SimdIsa isa : available_isas()) {
    if (isa != SimdIsa::Portable) {
      EXPECT_THROW(p2p_block(isa, make_kernel(CoreModel::Vatistas, 2), r, tx, ty, tz, u, v, w), std::invalid_argument);
    }
  }
  EXPECT_NO_THROW(p2p_block(SimdIsa::Portable, make_kernel(CoreModel::Vatistas, 2), r, tx, ty, tz, u, v, w));
  // Quantities of another (shorter) set of segments.
  Segments shorter;
  shorter.resize(20);
  for (size_t j = 0; j < shorter.size(); ++j) shorter.set(j, Vec3(0, 0, 0.1 * j), Vec3(1, 0, 0.1 * j), 1.0, 0.01);
  prepared.prepare(make_kernel(CoreModel::Vatistas, 2), shorter, SimdIsa::Portable);
  EXPECT_THROW(p2p_block(SimdIsa::Portable, make_kernel(CoreModel::Vatistas, 2), SegmentRange::of(s, 10, 30, &prepared),
                         tx, ty, tz, u, v, w),
               std::invalid_argument);
  const int b0 = 0, e0 = 5;
  EXPECT_THROW(p2p_block(SimdIsa::Portable, make_kernel(CoreModel::Vatistas, 2),
                         SegmentRanges{&s, &b0, &e0, 1, &prepared}, tx, ty, tz, u, v, w),
               std::invalid_argument);
}

// Lanes are independent: a target gives the same bits in any lane of its block, and an empty range
// leaves the block untouched.
TEST(P2pBlock, LanesAreIndependentAndEmptyRangesAddNothing) {
  std::mt19937 rng(77);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  Segments s;
  s.resize(300);
  for (size_t j = 0; j < s.size(); ++j) {
    const Vec3 a(U(rng), U(rng), U(rng));
    s.set(j, a, a + 0.3 * random_unit(rng), U(rng) - 0.5, 0.01);
  }
  BlockTargets<kTargetBlock> targets(rng, U);
  double *tx = targets.x, *ty = targets.y, *tz = targets.z;
  for (SimdIsa isa : available_isas()) {
    for (const SegmentKernel& k : all_kernels()) {
      alignas(64) double u[kTargetBlock] = {}, v[kTargetBlock] = {}, w[kTargetBlock] = {};
      p2p_block(isa, k, SegmentRange::of(s, 0, s.size()), tx, ty, tz, u, v, w);
      for (int shift = 1; shift < kTargetBlock; shift += 3) {
        alignas(64) double rx[kTargetBlock], ry[kTargetBlock], rz[kTargetBlock];
        alignas(64) double ru[kTargetBlock] = {}, rv[kTargetBlock] = {}, rw[kTargetBlock] = {};
        for (int t = 0; t < kTargetBlock; ++t) {
          const int from = (t + shift) % kTargetBlock;
          rx[t] = tx[from];
          ry[t] = ty[from];
          rz[t] = tz[from];
        }
        p2p_block(isa, k, SegmentRange::of(s, 0, s.size()), rx, ry, rz, ru, rv, rw);
        for (int t = 0; t < kTargetBlock; ++t) {
          const int from = (t + shift) % kTargetBlock;
          EXPECT_EQ(ru[t], u[from]) << label(isa, k) << " lane " << t;
          EXPECT_EQ(rv[t], v[from]) << label(isa, k) << " lane " << t;
          EXPECT_EQ(rw[t], w[from]) << label(isa, k) << " lane " << t;
        }
      }
      alignas(64) double eu[kTargetBlock], ev[kTargetBlock], ew[kTargetBlock];
      std::copy(u, u + kTargetBlock, eu);
      std::copy(v, v + kTargetBlock, ev);
      std::copy(w, w + kTargetBlock, ew);
      p2p_block(isa, k, SegmentRange::of(s, 5, 5), tx, ty, tz, eu, ev, ew);
      for (int t = 0; t < kTargetBlock; ++t) EXPECT_TRUE(eu[t] == u[t] && ev[t] == v[t] && ew[t] == w[t]) << t;
    }
  }
}

}  // namespace
}  // namespace fastwake
