// Tests of the treecode (fmm/octree, fmm/expansion, fmm/treecode), climbing the layers: Gauss
// rule and Taylor coefficients, one segment's multipole vs the kernel, M2M vs direct moments, the
// traversal with a counting visitor (no physics), then the full evaluator against DirectEvaluator on
// random clouds, a two-bladed helical tip-vortex wake and coaxial rings, near-field exactness in
// cores and at end points, and thread-count independence. Fixed seeds throughout.
#include "fmm/treecode.hpp"
#include "fmm/p2p.hpp"

#include "fast_evaluator_problems.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace fastwake {
namespace {

using namespace fastwake::testing;

Points treecode(const SegmentKernel& k, const Problem& p, const TreecodeOptions& o, TreecodeStats* stats = nullptr) {
  TreecodeEvaluator ev(k, o);
  Points out;
  ev.induced_velocity(p.segments, p.targets, out);
  if (stats) *stats = ev.last_stats();
  return out;
}

// ---- building blocks --------------------------------------------------------------------------

TEST(Expansion, GaussLegendreIsExactToDegree2nMinus1) {
  for (int n = 1; n <= 8; ++n) {
    std::vector<double> x, w;
    gauss_legendre(n, x, w);
    for (int d = 0; d <= 2 * n - 1; ++d) {
      double s = 0;
      for (int i = 0; i < n; ++i) s += w[size_t(i)] * std::pow(x[size_t(i)], d);
      EXPECT_NEAR(s, 1.0 / (d + 1), 1e-15) << "n=" << n << " degree " << d;
    }
  }
}

TEST(Expansion, TermIndexEnumeratesGradedOrder) {
  int expected = 0, harmonic = 0;
  for (int n = 0; n <= 6; ++n)
    for (int x = n; x >= 0; --x)
      for (int y = n - x; y >= 0; --y) {
        EXPECT_EQ(term_index(x, y, n - x - y), expected++);
        if (n - x - y <= 1) {
          EXPECT_EQ(harmonic_term_index(x, y, n - x - y), harmonic++);
        }
      }
  EXPECT_EQ(expected, term_count(6));
  EXPECT_EQ(harmonic, harmonic_term_count(6));
}

// Taylor coefficients b_k = ∂^k(1/r)/k! from the recurrence against closed forms.
TEST(Expansion, TaylorCoefficientsMatchClosedForms) {
  const SegmentExpansion e(4);
  const Vec3 r(0.3, -1.2, 0.7);
  const double x = r.x(), y = r.y(), z = r.z(), R = r.norm();
  const std::vector<double> b = e.taylor_coefficients(r);
  EXPECT_NEAR(b[size_t(term_index(0, 0, 0))], 1 / R, 1e-15);
  EXPECT_NEAR(b[size_t(term_index(1, 0, 0))], -x / std::pow(R, 3), 1e-15);
  EXPECT_NEAR(b[size_t(term_index(0, 2, 0))], (3 * y * y / std::pow(R, 5) - 1 / std::pow(R, 3)) / 2, 1e-15);
  EXPECT_NEAR(b[size_t(term_index(1, 1, 0))], 3 * x * y / std::pow(R, 5), 1e-15);
  EXPECT_NEAR(b[size_t(term_index(1, 1, 1))], -15 * x * y * z / std::pow(R, 7), 1e-15);
  // ∂x²∂z (1/r) = −15 x² z/r⁷ + 3 z/r⁵, divided by 2!.
  EXPECT_NEAR(b[size_t(term_index(2, 0, 1))], (-15 * x * x * z / std::pow(R, 7) + 3 * z / std::pow(R, 5)) / 2, 1e-14);
}

// The M2P (evaluate: the recurrence on the harmonic subset m_z ≤ 1, unrolled per degree up to
// p = 16, its rows in loops above) equals Σ_{1≤|m|≤order+1, m_z≤1} b_m Q_m with b from the general recurrence
// (taylor_coefficients), for random folded curl forms, every truncation order and a different
// target in every lane.
TEST(Expansion, EvaluateSumsTheTaylorCoefficientsAgainstTheCurlForm) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> q(-1.0, 1.0), x(-2.0, 2.0);
  for (int p : {0, 1, 2, 3, 5, 7, 9, 10, 12, 14, 16, 17, 24, 40}) {
    const SegmentExpansion e(p);
    std::vector<double> Q(size_t(e.curl_size()));
    for (double& v : Q) v = q(rng);
    std::vector<double> scratch(size_t(e.evaluate_scratch_size()), std::nan(""));  // must not be read unwritten
    const Vec3 c(0.1, -0.2, 0.3);
    alignas(64) double tx[kTargetBlock], ty[kTargetBlock], tz[kTargetBlock];
    for (int t = 0; t < kTargetBlock; ++t) {
      const Vec3 r = Vec3(x(rng), x(rng), x(rng)).normalized() * (1.5 + 0.3 * t);
      tx[t] = c.x() + r.x();
      ty[t] = c.y() + r.y();
      tz[t] = c.z() + r.z();
    }
    for (int order = 0; order <= p; ++order) {
      alignas(64) double u[kTargetBlock] = {}, v[kTargetBlock] = {}, w[kTargetBlock] = {};
      e.evaluate(Q.data(), c, tx, ty, tz, scratch.data(), u, v, w, order);
      for (int t = 0; t < kTargetBlock; ++t) {
        const std::vector<double> b = e.taylor_coefficients(Vec3(tx[t], ty[t], tz[t]) - c);
        Vec3 ref = Vec3::Zero(), scale = Vec3::Zero();
        for (int n = 1; n <= order + 1; ++n)
          for (int kx = n; kx >= 0; --kx)
            for (int kz = 0; kz <= std::min(1, n - kx); ++kz) {
              const int ky = n - kx - kz;
              const double bm = b[size_t(term_index(kx, ky, kz))];
              const double* qm = &Q[size_t(3 * harmonic_term_index(kx, ky, kz))];
              for (int d = 0; d < 3; ++d) {
                ref[d] += bm * qm[d];
                scale[d] += std::abs(bm * qm[d]);
              }
            }
        EXPECT_LE((Vec3(u[t], v[t], w[t]) - ref).norm(), 1e-14 * scale.norm())
            << "p=" << p << " order=" << order << " lane " << t << ": " << Vec3(u[t], v[t], w[t]).transpose()
            << " vs " << ref.transpose();
      }
    }
  }
}

// Folding onto m_z ≤ 1 (fold_harmonic) leaves the far field unchanged: for random curl forms,
// Σ_m b_m Q_m over every |m| ≤ D equals the folded sum for every degree D, at targets in every
// direction; the folded entries with m_z ≥ 2 are exactly zero. A wrong factor in the harmonic
// relation moves the sums by O(1) of their scale.
TEST(Expansion, HarmonicFoldingKeepsEveryDegreeOfTheFarField) {
  std::mt19937 rng(29);
  std::uniform_real_distribution<double> q(-1.0, 1.0), x(-2.0, 2.0);
  for (int p : {1, 2, 4, 7, 10, 16, 20}) {
    const SegmentExpansion e(p);
    std::vector<double> Q(size_t(3 * e.derivative_terms()));
    for (double& v : Q) v = q(rng);
    std::vector<double> F = Q;
    e.fold_harmonic(F.data());
    for (int n = 0; n <= p + 1; ++n)
      for (int kx = n; kx >= 0; --kx)
        for (int ky = n - kx; ky >= 0; --ky)
          if (n - kx - ky >= 2) {
            for (int d = 0; d < 3; ++d) EXPECT_EQ(F[size_t(3 * term_index(kx, ky, n - kx - ky) + d)], 0.0);
          }
    for (int i = 0; i < 6; ++i) {
      const Vec3 r = Vec3(x(rng), x(rng), x(rng)).normalized() * 1.3;
      const std::vector<double> b = e.taylor_coefficients(r);
      for (int D = 1; D <= p + 1; ++D) {
        Vec3 full = Vec3::Zero(), folded = Vec3::Zero(), scale = Vec3::Zero();
        for (int m = term_count(D - 1); m < term_count(D); ++m)  // degree D alone
          for (int d = 0; d < 3; ++d) {
            full[d] += b[size_t(m)] * Q[size_t(3 * m + d)];
            folded[d] += b[size_t(m)] * F[size_t(3 * m + d)];
            scale[d] += std::abs(b[size_t(m)] * Q[size_t(3 * m + d)]);
          }
        EXPECT_LE((folded - full).norm(), 1e-12 * scale.norm())
            << "p=" << p << " degree " << D << ": " << folded.transpose() << " vs " << full.transpose();
        EXPECT_GT(scale.norm(), 0.0);
      }
    }
  }
}

// One segment about an off-centre point, targets at 5–10 cell radii: the far-field error falls
// geometrically with the order.
TEST(Expansion, SingleSegmentErrorFallsGeometricallyWithOrder) {
  const Vec3 a(0.1, -0.2, 0.05), b(0.35, 0.1, -0.1);
  const Vec3 centre = a + 0.3 * (b - a) + Vec3(0.02, 0.01, -0.03);  // no symmetry about the centre
  const double radius = std::max((a - centre).norm(), (b - centre).norm());
  const double gamma = 1.7;
  Segments s;
  s.resize(1);
  s.set(0, a, b, gamma, 0.0);
  std::mt19937 rng(5);
  std::normal_distribution<double> nd;
  std::uniform_real_distribution<double> dist(5.0, 10.0);
  std::vector<Vec3> xs;
  for (int i = 0; i < 50; ++i) xs.push_back(centre + dist(rng) * radius * Vec3(nd(rng), nd(rng), nd(rng)).normalized());
  const SegmentKernel singular{CoreModel::Singular, 2};
  std::vector<double> err;
  for (int p : {2, 4, 6, 8}) {
    const SegmentExpansion e(p);
    std::vector<double> M(size_t(e.moment_size()), 0.0), scratch(size_t(e.moment_scratch_size()));
    e.p2m(SegmentRange::of(s, 0, 1), centre, M.data(), scratch.data());
    double worst = 0;
    for (const Vec3& x : xs) {
      const Vec3 ref = singular.velocity(x, a, b, gamma, 0.0);
      worst = std::max(worst, (e.velocity(M.data(), centre, x) - ref).norm() / ref.norm());
    }
    err.push_back(worst);
  }
  for (size_t i = 1; i < err.size(); ++i)
    EXPECT_LT(err[i], 0.1 * err[i - 1]) << "p=" << 2 * i << " → " << 2 * i + 2 << ": " << err[i - 1] << " → " << err[i];
  EXPECT_LT(err.back(), 1e-6) << err.back();
}

// Moments shifted from two children to the parent centre equal those computed directly there.
TEST(Expansion, M2MEqualsDirectMomentsAboutParent) {
  const Problem p = random_cloud(60, 1, 9);
  const int order = 10;
  const SegmentExpansion e(order);
  const Vec3 c1(0.3, 0.4, 0.5), c2(0.7, 0.6, 0.4), cp(0.5, 0.5, 0.5);
  std::vector<double> m1(size_t(e.moment_size()), 0.0), m2 = m1, shifted = m1, direct_m = m1;
  std::vector<double> scratch(size_t(e.moment_scratch_size()));
  e.p2m(SegmentRange::of(p.segments, 0, 30), c1, m1.data(), scratch.data());
  e.p2m(SegmentRange::of(p.segments, 30, 60), c2, m2.data(), scratch.data());
  e.m2m(m1.data(), c1, cp, shifted.data(), scratch.data());
  e.m2m(m2.data(), c2, cp, shifted.data(), scratch.data());
  e.p2m(SegmentRange::of(p.segments, 0, 60), cp, direct_m.data(), scratch.data());
  for (int n = 0; n <= order; ++n) {
    double scale = 0, diff = 0;
    for (int i = term_count(n - 1); i < term_count(n); ++i)
      for (int c = 0; c < 3; ++c) {
        scale = std::max(scale, std::abs(direct_m[size_t(3 * i + c)]));
        diff = std::max(diff, std::abs(direct_m[size_t(3 * i + c)] - shifted[size_t(3 * i + c)]));
      }
    EXPECT_LE(diff, 1e-12 * scale) << "degree " << n << ": diff " << diff << " scale " << scale;
  }
}

TEST(Octree, CellsCoverTheirSegmentsAndPartitionTheRange) {
  const Problem p = random_cloud(3000, 1, 13);
  const Octree tree(p.segments, 32);
  ASSERT_FALSE(tree.empty());
  EXPECT_EQ(tree.cell(0).begin, 0);
  EXPECT_EQ(tree.cell(0).end, 3000);
  const Segments& s = tree.segments();
  for (size_t ci = 0; ci < tree.cells().size(); ++ci) {
    const OctreeCell& c = tree.cells()[ci];
    if (c.is_leaf()) {
      EXPECT_LE(c.size(), 32);
    } else {
      EXPECT_EQ(tree.cell(c.first_child).begin, c.begin);
      EXPECT_EQ(tree.cell(c.first_child + c.child_count - 1).end, c.end);
      for (int k = 1; k < c.child_count; ++k)
        EXPECT_EQ(tree.cell(c.first_child + k).begin, tree.cell(c.first_child + k - 1).end);
    }
    for (int i = c.begin; i < c.end; ++i) {
      const size_t j = size_t(i);
      EXPECT_LE((Vec3(s.ax[j], s.ay[j], s.az[j]) - c.centre).norm(), c.radius * (1 + 1e-14));
      EXPECT_LE((Vec3(s.bx[j], s.by[j], s.bz[j]) - c.centre).norm(), c.radius * (1 + 1e-14));
      EXPECT_LE(s.rc[j], c.rc_max);
    }
  }
  // The permutation is a permutation and the copy follows it.
  std::vector<int> seen(3000, 0);
  for (size_t i = 0; i < 3000; ++i) {
    ++seen[size_t(tree.order()[i])];
    EXPECT_EQ(s.gamma[i], p.segments.gamma[size_t(tree.order()[i])]);
  }
  for (int v : seen) EXPECT_EQ(v, 1);
}

// morton_order (the trees' sort: a radix sort in parallel chunks, then merges) is the order by
// (Morton key, index): points on a coarse grid give many equal keys, sizes span the small-input
// path, one chunk and several (5 threads: an odd number of chunks to merge).
TEST(Octree, MortonOrderSortsByKeyThenIndex) {
  const int saved = omp_get_max_threads();
  std::mt19937 rng(41);
  std::uniform_int_distribution<int> cell(0, 40);
  for (int n : {5, 700, 40000, 200001}) {
    Points p(3, n);
    for (int i = 0; i < n; ++i) p.col(i) = Vec3(cell(rng), cell(rng), i % 7 == 0 ? 40.0 : cell(rng) * 0.01);
    const Vec3 lo = p.rowwise().minCoeff();
    const double side = (p.rowwise().maxCoeff() - lo).maxCoeff() * (1.0 + 1e-12);
    std::vector<std::pair<uint64_t, int>> ref;
    for (int i = 0; i < n; ++i) ref.emplace_back(morton_key(p.col(i), lo, side), i);
    std::sort(ref.begin(), ref.end());
    for (int threads : {1, 2, 5}) {
      omp_set_num_threads(threads);
      const std::vector<int> order = morton_order(p);
      ASSERT_EQ(order.size(), size_t(n));
      long wrong = 0;
      for (int i = 0; i < n; ++i) wrong += order[size_t(i)] != ref[size_t(i)].second;
      EXPECT_EQ(wrong, 0) << n << " points, " << threads << " threads";
    }
  }
  omp_set_num_threads(saved);
}

// The cell geometry is built bottom-up with a pruned radius search; it must be the full scan's,
// bit for bit: centre = the middle of the end points' bounding box, radius = the largest distance
// from it to an end point, rc_max = the largest core. Random, helical and long-segment sources, a
// point (target) tree, and leaves of 1 (cells down to the level limit).
TEST(Octree, CellGeometryIsTheFullScansBitForBit) {
  Problem long_segments = random_cloud(2000, 400, 29);
  for (size_t i = 0; i < long_segments.segments.size(); i += 3) long_segments.segments.bx[i] += 0.7;
  const Octree trees[] = {Octree(random_cloud(3000, 1, 13).segments, 32), Octree(rotor_helices(300, 8).segments, 16),
                          Octree(long_segments.segments, 8), Octree(long_segments.targets, 4),
                          Octree(random_cloud(500, 1, 3).segments, 1)};
  for (const Octree& tree : trees) {
    const Segments& s = tree.segments();
    long wrong = 0;
    for (const OctreeCell& c : tree.cells()) {
      Vec3 lo = Vec3::Constant(INFINITY), hi = Vec3::Constant(-INFINITY);
      double rc = 0;
      for (int i = c.begin; i < c.end; ++i) {
        const size_t j = size_t(i);
        lo = lo.cwiseMin(Vec3(s.ax[j], s.ay[j], s.az[j])).cwiseMin(Vec3(s.bx[j], s.by[j], s.bz[j]));
        hi = hi.cwiseMax(Vec3(s.ax[j], s.ay[j], s.az[j])).cwiseMax(Vec3(s.bx[j], s.by[j], s.bz[j]));
        rc = std::max(rc, std::abs(s.rc[j]));
      }
      const Vec3 centre = 0.5 * (lo + hi);
      double r2 = 0;
      for (int i = c.begin; i < c.end; ++i) {
        const size_t j = size_t(i);
        r2 = std::max({r2, (Vec3(s.ax[j], s.ay[j], s.az[j]) - centre).squaredNorm(),
                       (Vec3(s.bx[j], s.by[j], s.bz[j]) - centre).squaredNorm()});
      }
      wrong += !(c.centre == centre && c.radius == std::sqrt(r2) && c.rc_max == rc);
    }
    EXPECT_EQ(wrong, 0) << "of " << tree.cells().size() << " cells";
    EXPECT_GT(tree.levels(), 2);
  }
}

// ---- traversal: a counting visitor, no physics -----------------------------------------------

struct CountVisitor {
  const Octree& tree;
  const TargetBlocks& blocks;
  long block = 0;
  std::vector<int>& counts;  // [target][original segment]
  size_t nseg;
  long far_cells = 0, near_cells = 0;
  void add(int ci) {
    const OctreeCell& c = tree.cell(ci);
    for (int t = 0; t < kTargetBlock; ++t) {
      if (block * kTargetBlock + t >= long(blocks.order.size())) break;  // padding lanes
      const auto target = size_t(blocks.target(block, t));
      for (int i = c.begin; i < c.end; ++i) ++counts[target * nseg + size_t(tree.order()[size_t(i)])];
    }
  }
  void far(int ci) {
    ++far_cells;
    add(ci);
  }
  void near(int ci) {
    ++near_cells;
    add(ci);
  }
};

TEST(Traversal, EveryTargetSeesEverySourceExactlyOnce) {
  const Problem p = random_cloud(1500, 333, 17);
  const Octree tree(p.segments, 16);
  const TargetBlocks blocks = make_target_blocks(p.targets);
  const size_t nseg = p.segments.size();
  std::vector<int> counts(size_t(p.targets.cols()) * nseg, 0);
  CountVisitor vis{tree, blocks, 0, counts, nseg};
  std::vector<int> stack;
  stack.reserve(stack_capacity(tree));
  const Acceptance mac{0.5, core_distance_factor(SegmentKernel{}, 1e-6)};
  for (long b = 0; b < blocks.blocks(); ++b) {
    vis.block = b;
    traverse(tree, blocks.spheres[size_t(b)], mac, stack, vis);
  }
  long wrong = 0;
  for (int c : counts) wrong += c != 1;
  EXPECT_EQ(wrong, 0) << "(target, source) pairs not seen exactly once";
  EXPECT_GT(vis.far_cells, 0);
  EXPECT_GT(vis.near_cells, 0);
  EXPECT_LE(stack.capacity(), stack_capacity(tree)) << "the walk outgrew its reserved stack";
}

// The visitor's near ranges: one that starts where the gathered one ends extends it, so the walk
// of sibling leaves becomes one long P2P range. The sources are then summed in the same order as
// range by range, so the sums must be bit for bit those of one p2p_block call per range, and the
// pair count must not change.
TEST(Traversal, AdjacentNearRangesMergeWithoutChangingTheSums) {
  const Problem p = random_cloud(900, kTargetBlock, 23);
  const Octree tree(p.segments, 16);
  const SegmentKernel kernel;
  const SegmentExpansion expansion(4);
  alignas(64) double tx[kTargetBlock], ty[kTargetBlock], tz[kTargetBlock];
  for (int t = 0; t < kTargetBlock; ++t) {
    tx[t] = p.targets(0, t);
    ty[t] = p.targets(1, t);
    tz[t] = p.targets(2, t);
  }
  const std::vector<std::pair<int, int>> ranges = {{0, 100}, {100, 250}, {250, 251}, {300, 400},
                                                   {400, 900}, {120, 130}, {130, 140}};
  alignas(64) double u[kTargetBlock] = {}, v[kTargetBlock] = {}, w[kTargetBlock] = {};
  std::vector<double> scratch(static_cast<size_t>(expansion.evaluate_scratch_size()));
  VelocityVisitor vis{tree, expansion, kernel, nullptr, nullptr, tx, ty, tz, scratch.data(), u, v, w};
  long pairs = 0;
  for (const auto& [b, e] : ranges) {
    vis.near_range(b, e);
    pairs += static_cast<long>(e - b) * kTargetBlock;
  }
  EXPECT_EQ(vis.near_count, 3) << "[0, 251), [300, 900) and [120, 140)";
  EXPECT_EQ(vis.near_pairs, pairs);
  vis.flush();

  alignas(64) double ru[kTargetBlock] = {}, rv[kTargetBlock] = {}, rw[kTargetBlock] = {};
  for (const auto& [b, e] : ranges)
    p2p_block(kernel, SegmentRange::of(tree.segments(), size_t(b), size_t(e)), tx, ty, tz, ru, rv, rw);
  for (int t = 0; t < kTargetBlock; ++t) {
    EXPECT_EQ(u[t], ru[t]) << "lane " << t;
    EXPECT_EQ(v[t], rv[t]) << "lane " << t;
    EXPECT_EQ(w[t], rw[t]) << "lane " << t;
  }
  EXPECT_NE(ru[0], 0.0);
}

TEST(Traversal, TargetBlocksCoverEveryTargetOnceInsideTheirSpheres) {
  const Problem p = random_cloud(10, 1003, 3);
  const TargetBlocks tb = make_target_blocks(p.targets);
  ASSERT_EQ(tb.blocks(), (1003 + kTargetBlock - 1) / kTargetBlock);
  std::vector<int> seen(1003, 0);
  for (int i : tb.order) ++seen[size_t(i)];
  for (int v : seen) EXPECT_EQ(v, 1);
  for (long b = 0; b < tb.blocks(); ++b)
    for (int t = 0; t < kTargetBlock; ++t)
      EXPECT_LE((p.targets.col(tb.target(b, t)) - tb.spheres[size_t(b)].centre).norm(),
                tb.spheres[size_t(b)].radius * (1 + 1e-14));
}

// ---- full evaluator vs direct -----------------------------------------------------------------

void check_against_direct(const char* label, const Problem& p, const SegmentKernel& k) {
  const Points ref = direct(k, p);
  std::vector<double> err;
  for (int order : {2, 4, 6, 8}) {
    TreecodeOptions o;
    o.order = order;
    o.min_far_size = 0;
    TreecodeStats st;
    err.push_back(rel_l2(treecode(k, p, o, &st), ref));
    EXPECT_GT(st.far_evaluations, 0) << label << ": no far field used";
  }
  std::printf("%s: p=2,4,6,8 -> %.3e %.3e %.3e %.3e\n", label, err[0], err[1], err[2], err[3]);
  for (size_t i = 1; i < err.size(); ++i)
    EXPECT_LT(err[i], err[i - 1]) << label << " p=" << 2 * i << " → " << 2 * i + 2 << ": " << err[i - 1] << " → "
                                  << err[i];
  // At the chosen (p, θ) for each tolerance: with the default cost balance, and with every accepted
  // cell forced through its multipole (min_far_size = 0), which tests the (p, θ) choice itself.
  for (double tol : {1e-2, 1e-3, 1e-6, 1e-9})
    for (int forced : {0, 1}) {
    TreecodeOptions o;
    o.tolerance = tol;
    if (forced) o.min_far_size = 0;
    TreecodeStats st;
    const double e = rel_l2(treecode(k, p, o, &st), ref);
    EXPECT_LT(e, tol) << label << ": tolerance " << tol << (forced ? " (all accepted cells as multipoles)" : "")
                      << " gave relative L2 error " << e;
    std::printf("%s: tolerance %.0e%s -> relative L2 error %.3e (%ld far evaluations)\n", label, tol,
                forced ? " forced" : "", e, st.far_evaluations);
    ::testing::Test::RecordProperty(
        std::string(label).append(forced ? "_forced_err_at_" : "_err_at_").append(std::to_string(tol)),
        std::to_string(e));
  }
}

TEST(TreecodeEvaluator, RandomCloudMatchesDirect) {
  check_against_direct("random", random_cloud(4000, 2000, 21), SegmentKernel{});
}

TEST(TreecodeEvaluator, RotorHelicesMatchDirect) {
  check_against_direct("helices", rotor_helices(400, 22), SegmentKernel{});
}

TEST(TreecodeEvaluator, CoaxialRingsMatchDirect) {
  check_against_direct("rings", coaxial_rings(12, 300), SegmentKernel{});
}

// The (p, θ) rule alone: with the singular law there is no core criterion, so at every tolerance
// the multipoles carry most of the field; the error must still be below the tolerance.
TEST(TreecodeEvaluator, SingularLawMeetsTolerancesThroughMultipoles) {
  const SegmentKernel singular{CoreModel::Singular, 2};
  const Problem problems[] = {random_cloud(3000, 1500, 61), coaxial_rings(10, 300), rotor_helices(300, 62)};
  for (const Problem& p : problems) {
    const Points ref = direct(singular, p);
    for (double tol : {1e-2, 1e-3, 1e-6, 1e-9}) {
      TreecodeOptions o;
      o.tolerance = tol;
      o.min_far_size = 0;
      TreecodeStats st;
      const double e = rel_l2(treecode(singular, p, o, &st), ref);
      EXPECT_GT(st.far_evaluations, 0);
      EXPECT_LT(e, tol) << p.segments.size() << " segments: tolerance " << tol << " gave " << e;
      std::printf("singular, %zu segments: tolerance %.0e -> %.3e (%ld far evaluations)\n", p.segments.size(), tol, e,
                  st.far_evaluations);
    }
  }
}

// The work count: with an opening angle too small to accept anything, every (segment, target lane)
// pair is near and there are no multipole terms; with the default angle the multipoles replace
// most pairs, and the count (in exact interactions) falls below direct summation's.
TEST(TreecodeEvaluator, CountsItsWork) {
  const Problem p = random_cloud(4000, 2000, 23);
  Points out;
  TreecodeOptions closed;
  closed.theta = 1e-6;
  TreecodeEvaluator none(SegmentKernel{}, closed), normal(SegmentKernel{}, TreecodeOptions{1e-3});
  none.induced_velocity(p.segments, p.targets, out);
  const long lanes = (p.targets.cols() + kTargetBlock - 1) / kTargetBlock * kTargetBlock;
  EXPECT_EQ(none.last_stats().far_terms, 0);
  EXPECT_EQ(none.last_stats().near_pairs, static_cast<long>(p.segments.size()) * lanes);
  EXPECT_GE(none.last_stats().work, static_cast<double>(none.last_stats().near_pairs));
  normal.induced_velocity(p.segments, p.targets, out);
  const TreecodeStats& st = normal.last_stats();
  EXPECT_GT(st.far_terms, st.far_evaluations);  // at least harmonic_term_count(2) = 9 terms each
  EXPECT_LT(st.work, 0.8 * static_cast<double>(p.segments.size()) * static_cast<double>(lanes));
}

// With nothing accepted (tiny θ) the treecode is the P2P kernel over all segments in tree order:
// equal to direct to rounding for every target, including those inside cores and exactly on end
// points (zero contribution) — for every core model.
TEST(TreecodeEvaluator, NearFieldIsTheDirectKernel) {
  Problem p = random_cloud(500, 300, 31);
  for (int t = 20; t < 40; ++t) {  // inside cores: on the segment, off its line by rc/3
    const size_t j = size_t(t);
    const Vec3 a(p.segments.ax[j], p.segments.ay[j], p.segments.az[j]), b(p.segments.bx[j], p.segments.by[j], p.segments.bz[j]);
    const Vec3 n = (b - a).unitOrthogonal();
    p.targets.col(t) = 0.5 * (a + b) + (p.segments.rc[j] / 3) * n;
  }
  for (CoreModel m : {CoreModel::Singular, CoreModel::Vatistas, CoreModel::Rankine, CoreModel::CutOff}) {
    SegmentKernel k{m, 2};
    TreecodeOptions o;
    o.theta = 1e-6;
    TreecodeStats st;
    const Points tc = treecode(k, p, o, &st), ref = direct(k, p);
    EXPECT_EQ(st.far_evaluations, 0);
    for (Eigen::Index t = 0; t < p.targets.cols(); ++t)
      EXPECT_LE((tc.col(t) - ref.col(t)).norm(), 1e-13 * ref.col(t).norm() + 1e-300)
          << to_string(m) << " target " << t << ": " << tc.col(t).transpose() << " vs " << ref.col(t).transpose();
  }
}

// At default settings, targets inside cores and exactly on helix nodes get the direct value to the
// tolerance relative to the field scale (their own segments are near field, exact).
TEST(TreecodeEvaluator, TargetsInCoresAndOnEndPointsAgreeWithDirect) {
  const Problem p = rotor_helices(400, 41);
  const SegmentKernel k;
  const Points tc = treecode(k, p, TreecodeOptions{}), ref = direct(k, p);
  const double scale = ref.norm() / std::sqrt(double(ref.cols()));
  double worst = 0;
  for (Eigen::Index t = 0; t < p.targets.cols(); ++t) {
    ASSERT_TRUE(tc.col(t).allFinite()) << t;
    worst = std::max(worst, (tc.col(t) - ref.col(t)).norm() / scale);
  }
  EXPECT_LT(worst, 1e-6) << "largest error relative to the RMS velocity";
}

TEST(TreecodeEvaluator, BitIdenticalForOneAndTwoThreads) {
  ThreadCountGuard guard;
  const Problem p = random_cloud(3000, 1001, 51);
  TreecodeEvaluator ev{SegmentKernel{}, TreecodeOptions{}};
  Points one, two;
  omp_set_num_threads(1);
  ev.induced_velocity(p.segments, p.targets, one);
  omp_set_num_threads(2);
  ev.induced_velocity(p.segments, p.targets, two);
  long differing = 0;
  for (Eigen::Index t = 0; t < one.cols(); ++t)
    for (int c = 0; c < 3; ++c) differing += one(c, t) != two(c, t);  // exact on purpose
  EXPECT_EQ(differing, 0);
  EXPECT_GT(ev.last_stats().far_evaluations, 0);
}

TEST(TreecodeEvaluator, EmptyInputs) {
  TreecodeEvaluator ev;
  const Problem p = random_cloud(10, 17, 3);
  Points out = Points::Constant(3, 4, 7.0);
  ev.induced_velocity(Segments{}, p.targets, out);
  ASSERT_EQ(out.cols(), 17);
  EXPECT_TRUE((out.array() == 0.0).all());
  ev.induced_velocity(p.segments, Points(3, 0), out);
  EXPECT_EQ(out.cols(), 0);
}

TEST(TreecodeEvaluator, FactoryAndOptions) {
  const auto ev = make_evaluator(EvaluatorKind::Treecode, SegmentKernel{});
  ASSERT_NE(ev, nullptr);
  EXPECT_EQ(ev->name(), "treecode");
  TreecodeOptions bad;
  bad.tolerance = 0;
  EXPECT_FALSE(bad.validate().empty());
  EXPECT_THROW(TreecodeEvaluator(SegmentKernel{}, bad), std::invalid_argument);
  TreecodeOptions o;
  o.order = 3;
  o.theta = 0.4;
  o.leaf_size = 20;
  const TreecodeParameters tp = treecode_parameters(o);
  EXPECT_EQ(tp.order, 3);
  EXPECT_EQ(tp.theta, 0.4);
  EXPECT_EQ(tp.leaf_size, 20);
  EXPECT_LT(treecode_parameters(TreecodeOptions{1e-3}).order, treecode_parameters(TreecodeOptions{1e-9}).order);
}

}  // namespace
}  // namespace fastwake
