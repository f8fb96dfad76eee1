// Tests of the FMM (fmm/expansion M2L/L2L/L2P, fmm/fmm), climbing the layers: the operator chain
// P2M → M2M → M2L → L2L → L2P for one segment against the singular kernel, L2L exactness, the
// SIMD-batched M2L against single ones, the dual-tree traversal with a pair count (no physics), then
// the evaluator against DirectEvaluator on random clouds, helical wakes and coaxial rings at
// tolerances 1e-2, 1e-3, 1e-6, 1e-9, cores and end points, and thread-count independence. Fixed seeds.
#include "fmm/fmm.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "fast_evaluator_problems.hpp"

namespace fastwake {
namespace {

using namespace fastwake::testing;

Points fmm(const SegmentKernel& k, const Problem& p, const TreecodeOptions& o, FmmStats* stats = nullptr) {
  FmmEvaluator ev(k, o);
  Points out;
  ev.induced_velocity(p.segments, p.targets, out);
  if (stats) *stats = ev.last_stats();
  return out;
}

// The whole chain for one segment: moments about a leaf centre, shifted to its parent, translated
// to a target cell's parent centre, shifted to the target cell's centre, evaluated at targets
// around it. Against the singular kernel; the error must fall geometrically with the order (the
// separation ratio here is (r_T + r_S)/R ≈ 0.33, so ~0.33^(p+1)).
TEST(FmmOperators, ChainP2MToL2PFallsGeometricallyWithOrder) {
  const Vec3 a(0.1, -0.2, 0.05), b(0.35, 0.1, -0.1);
  const Vec3 leaf = a + 0.3 * (b - a) + Vec3(0.02, 0.01, -0.03), parent = leaf + Vec3(0.05, -0.04, 0.06);
  const Vec3 tparent(2.1, 1.2, -0.8), tcell = tparent + Vec3(-0.06, 0.05, 0.04);
  const double gamma = 1.3;
  Segments s;
  s.resize(1);
  s.set(0, a, b, gamma, 0.0);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> off(-0.2, 0.2);
  std::vector<Vec3> xs;
  for (int i = 0; i < 40; ++i) xs.push_back(tcell + Vec3(off(rng), off(rng), off(rng)));
  const SegmentKernel singular{CoreModel::Singular, 2};
  std::vector<double> err;
  for (int p : {3, 6, 9, 12}) {
    const SegmentExpansion e(p);
    std::vector<double> M(size_t(e.moment_size()), 0.0), Mp = M, Q(size_t(e.curl_size()));
    std::vector<double> U(size_t(e.local_size()), 0.0), Uc = U;
    std::vector<double> ms(size_t(e.moment_scratch_size())), ls(size_t(e.local_scratch_size()));
    e.p2m(SegmentRange::of(s, 0, 1), leaf, M.data(), ms.data());
    e.m2m(M.data(), leaf, parent, Mp.data(), ms.data());
    e.curl_form(Mp.data(), Q.data(), ms.data());
    const double* qs[1] = {Q.data()};
    e.m2l(1, qs, &parent, tparent, U.data(), ls.data());
    e.l2l(U.data(), tparent, tcell, Uc.data(), ls.data());
    double worst = 0;
    for (const Vec3& x : xs) {
      const Vec3 ref = singular.velocity(x, a, b, gamma, 0.0);
      worst = std::max(worst, (e.local_velocity(Uc.data(), tcell, x) - ref).norm() / ref.norm());
    }
    err.push_back(worst);
  }
  std::printf("chain: p=3,6,9,12 -> %.3e %.3e %.3e %.3e\n", err[0], err[1], err[2], err[3]);
  for (size_t i = 1; i < err.size(); ++i)
    EXPECT_LT(err[i], 0.05 * err[i - 1]) << "step " << i << ": " << err[i - 1] << " → " << err[i];
  EXPECT_LT(err.back(), 1e-7);
}

// U_0 of an M2L is the multipole's value at the target centre (the treecode's evaluation), and a
// batch of kTargetBlock sources in one M2L equals the sum of single M2Ls to rounding.
TEST(FmmOperators, BatchedM2LEqualsSingleOnesAndItsConstantTermIsTheMultipole) {
  const Problem p = random_cloud(80, 1, 13);
  const SegmentExpansion e(8);
  std::vector<std::vector<double>> Qs;
  std::vector<Vec3> centres;
  std::vector<double> ms(size_t(e.moment_scratch_size())), ls(size_t(e.local_scratch_size()));
  for (int i = 0; i < kTargetBlock; ++i) {
    const Vec3 c(0.1 * i, 0.05 * i, -0.02 * i);
    std::vector<double> M(size_t(e.moment_size()), 0.0), Q(size_t(e.curl_size()));
    e.p2m(SegmentRange::of(p.segments, size_t(10 * i), size_t(10 * i + 10)), c, M.data(), ms.data());
    e.curl_form(M.data(), Q.data(), ms.data());
    Qs.push_back(Q);
    centres.push_back(c);
  }
  const Vec3 z(4.0, -3.0, 2.5);
  std::vector<double> batched(size_t(e.local_size()), 0.0), singles = batched;
  const double* qp[kTargetBlock];
  for (int i = 0; i < kTargetBlock; ++i) qp[i] = Qs[size_t(i)].data();
  e.m2l(kTargetBlock, qp, centres.data(), z, batched.data(), ls.data());
  Vec3 multipole = Vec3::Zero();
  for (int i = 0; i < kTargetBlock; ++i) {
    std::vector<double> one(size_t(e.local_size()), 0.0), M(size_t(e.moment_size()), 0.0);
    e.m2l(1, &qp[i], &centres[size_t(i)], z, one.data(), ls.data());
    for (size_t k = 0; k < one.size(); ++k) singles[k] += one[k];
    e.p2m(SegmentRange::of(p.segments, size_t(10 * i), size_t(10 * i + 10)), centres[size_t(i)], M.data(), ms.data());
    multipole += e.velocity(M.data(), centres[size_t(i)], z);
  }
  double scale = 0, diff = 0;
  for (size_t k = 0; k < singles.size(); ++k) {
    scale = std::max(scale, std::abs(singles[k]));
    diff = std::max(diff, std::abs(batched[k] - singles[k]));
  }
  EXPECT_LE(diff, 1e-13 * scale);
  EXPECT_LE((Vec3(batched[0], batched[1], batched[2]) - multipole).norm(), 1e-13 * multipole.norm());
}

// Re-centring is exact: the shifted polynomial has the same values everywhere.
TEST(FmmOperators, L2LIsExact) {
  const SegmentExpansion e(7);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> coef(-1.0, 1.0);
  std::vector<double> U(size_t(e.local_size())), V(size_t(e.local_size()), 0.0), ls(size_t(e.local_scratch_size()));
  for (double& c : U) c = coef(rng);
  const Vec3 z(0.3, -0.1, 0.2), zc(0.25, -0.02, 0.31);
  e.l2l(U.data(), z, zc, V.data(), ls.data());
  for (int i = 0; i < 10; ++i) {
    const Vec3 x = zc + 0.1 * Vec3(coef(rng), coef(rng), coef(rng));
    const Vec3 ref = e.local_velocity(U.data(), z, x);
    EXPECT_LE((e.local_velocity(V.data(), zc, x) - ref).norm(), 1e-13 * ref.norm());
  }
}

// ---- traversal ---------------------------------------------------------------------------------

// Every (target, segment) pair is covered exactly once by the lists: M2L of a cell and its
// ancestors, near lists, and the per-block walks of the leaf lists.
TEST(FmmTraversal, EveryTargetSeesEverySourceExactlyOnce) {
  for (const auto& [label, p] : {std::pair<const char*, Problem>{"random", random_cloud(2000, 700, 17)},
                                 std::pair<const char*, Problem>{"helices", rotor_helices(200, 5)}}) {
    const Octree S(p.segments, 12), T(p.targets, 16);
    TreecodeOptions o;
    o.tolerance = 1e-3;
    FmmParameters prm = fmm_parameters(o);
    prm.min_far_size = 4;
    prm.split_factor = 2;
    InteractionLists lists;
    build_interaction_lists(T, S, prm, SegmentKernel{}, lists);
    const size_t nseg = p.segments.size(), ntar = size_t(p.targets.cols());
    std::vector<int> counts(ntar * nseg, 0);
    auto cover = [&](int t, const OctreeCell& src) {
      const OctreeCell& tc = T.cell(t);
      for (int i = tc.begin; i < tc.end; ++i)
        for (int j = src.begin; j < src.end; ++j)
          ++counts[size_t(T.order()[size_t(i)]) * nseg + size_t(S.order()[size_t(j)])];
    };
    long m2l = 0, leaf = 0;
    for (int t = 0; t < int(T.cells().size()); ++t) {
      for (int k = lists.m2l_begin[size_t(t)]; k < lists.m2l_begin[size_t(t) + 1]; ++k, ++m2l)
        cover(t, S.cell(lists.m2l_source[size_t(k)]));
      for (int k = lists.near_begin[size_t(t)]; k < lists.near_begin[size_t(t) + 1]; ++k)
        cover(t, S.cell(lists.near_source[size_t(k)]));
      for (int k = lists.leaf_begin[size_t(t)]; k < lists.leaf_begin[size_t(t) + 1]; ++k, ++leaf) {
        EXPECT_TRUE(T.cell(t).is_leaf());
        cover(t, S.cell(lists.leaf_source[size_t(k)]));  // the walk covers the subtree once (Traversal test)
      }
    }
    long wrong = 0;
    for (int c : counts) wrong += c != 1;
    EXPECT_EQ(wrong, 0) << label << ": (target, source) pairs not seen exactly once";
    EXPECT_GT(m2l, 0) << label;
    EXPECT_GT(leaf, 0) << label;
  }
}

// ---- full evaluator vs direct ------------------------------------------------------------------

void check_against_direct(const char* label, const Problem& p, const SegmentKernel& k) {
  const Points ref = direct(k, p);
  std::vector<double> err;
  for (int order : {2, 4, 6, 8}) {
    TreecodeOptions o;
    o.order = order;
    o.theta = 0.5;
    o.min_far_size = 0;
    FmmStats st;
    err.push_back(rel_l2(fmm(k, p, o, &st), ref));
    EXPECT_GT(st.m2l, 0) << label << ": no M2L used";
  }
  std::printf("%s: p=2,4,6,8 -> %.3e %.3e %.3e %.3e\n", label, err[0], err[1], err[2], err[3]);
  for (size_t i = 1; i < err.size(); ++i)
    EXPECT_LT(err[i], 0.5 * err[i - 1]) << label << " p=" << 2 * i << " → " << 2 * i + 2 << ": " << err[i - 1]
                                        << " → " << err[i];
  for (double tol : {1e-2, 1e-3, 1e-6, 1e-9})
    for (int forced : {0, 1}) {
      TreecodeOptions o;
      o.tolerance = tol;
      if (forced) o.min_far_size = 0;
      FmmStats st;
      const double e = rel_l2(fmm(k, p, o, &st), ref);
      EXPECT_LT(e, tol) << label << ": tolerance " << tol << (forced ? " (all accepted cells as multipoles)" : "")
                        << " gave relative L2 error " << e;
      std::printf("%s: tolerance %.0e%s -> relative L2 error %.3e (%ld M2L, %ld M2P)\n", label, tol,
                  forced ? " forced" : "", e, st.m2l, st.m2p);
    }
}

TEST(FmmEvaluator, RandomCloudMatchesDirect) { check_against_direct("random", random_cloud(4000, 2000, 21), SegmentKernel{}); }

TEST(FmmEvaluator, RotorHelicesMatchDirect) { check_against_direct("helices", rotor_helices(400, 22), SegmentKernel{}); }

TEST(FmmEvaluator, CoaxialRingsMatchDirect) { check_against_direct("rings", coaxial_rings(12, 300), SegmentKernel{}); }

// Without a core the far field carries most of the work: the (p, θ) rule alone must meet every
// tolerance.
TEST(FmmEvaluator, SingularLawMeetsTolerancesThroughMultipoles) {
  const SegmentKernel singular{CoreModel::Singular, 2};
  const Problem problems[] = {random_cloud(3000, 1500, 61), coaxial_rings(10, 300), rotor_helices(300, 62)};
  for (const Problem& p : problems) {
    const Points ref = direct(singular, p);
    for (double tol : {1e-2, 1e-3, 1e-6, 1e-9}) {
      TreecodeOptions o;
      o.tolerance = tol;
      o.min_far_size = 0;
      FmmStats st;
      const double e = rel_l2(fmm(singular, p, o, &st), ref);
      EXPECT_GT(st.m2l, 0);
      EXPECT_LT(e, tol) << p.segments.size() << " segments: tolerance " << tol << " gave " << e;
      std::printf("singular, %zu segments: tolerance %.0e -> %.3e (%ld M2L)\n", p.segments.size(), tol, e, st.m2l);
    }
  }
}

// With nothing accepted the FMM is the P2P kernel: equal to direct to rounding at every target,
// inside cores and on end points, for every core model.
TEST(FmmEvaluator, NearFieldIsTheDirectKernel) {
  Problem p = random_cloud(500, 300, 31);
  for (int t = 20; t < 40; ++t) {
    const size_t j = size_t(t);
    const Vec3 a(p.segments.ax[j], p.segments.ay[j], p.segments.az[j]), b(p.segments.bx[j], p.segments.by[j], p.segments.bz[j]);
    p.targets.col(t) = 0.5 * (a + b) + (p.segments.rc[j] / 3) * (b - a).unitOrthogonal();
  }
  for (CoreModel m : {CoreModel::Singular, CoreModel::Vatistas, CoreModel::Rankine, CoreModel::CutOff}) {
    const SegmentKernel k{m, 2};
    TreecodeOptions o;
    o.theta = 1e-6;
    FmmStats st;
    const Points f = fmm(k, p, o, &st), ref = direct(k, p);
    EXPECT_EQ(st.m2l + st.m2p, 0);
    for (Eigen::Index t = 0; t < p.targets.cols(); ++t)
      EXPECT_LE((f.col(t) - ref.col(t)).norm(), 1e-13 * ref.col(t).norm() + 1e-300) << to_string(m) << " target " << t;
  }
}

TEST(FmmEvaluator, TargetsInCoresAndOnEndPointsAgreeWithDirect) {
  const Problem p = rotor_helices(400, 41);
  const SegmentKernel k;
  const Points f = fmm(k, p, TreecodeOptions{}), ref = direct(k, p);
  const double scale = ref.norm() / std::sqrt(double(ref.cols()));
  double worst = 0;
  for (Eigen::Index t = 0; t < p.targets.cols(); ++t) {
    ASSERT_TRUE(f.col(t).allFinite()) << t;
    worst = std::max(worst, (f.col(t) - ref.col(t)).norm() / scale);
  }
  EXPECT_LT(worst, 1e-6) << "largest error relative to the RMS velocity";
}

TEST(FmmEvaluator, BitIdenticalForOneAndTwoThreads) {
  ThreadCountGuard guard;
  const Problem p = random_cloud(3000, 1001, 51);
  TreecodeOptions o;
  o.min_far_size = 0;
  FmmEvaluator ev{SegmentKernel{}, o};
  Points one, two;
  omp_set_num_threads(1);
  ev.induced_velocity(p.segments, p.targets, one);
  omp_set_num_threads(2);
  ev.induced_velocity(p.segments, p.targets, two);
  long differing = 0;
  for (Eigen::Index t = 0; t < one.cols(); ++t)
    for (int c = 0; c < 3; ++c) differing += one(c, t) != two(c, t);  // exact on purpose
  EXPECT_EQ(differing, 0);
  EXPECT_GT(ev.last_stats().m2l, 0);
}

TEST(FmmEvaluator, EmptyInputsAndFactory) {
  FmmEvaluator ev;
  const Problem p = random_cloud(10, 17, 3);
  Points out = Points::Constant(3, 4, 7.0);
  ev.induced_velocity(Segments{}, p.targets, out);
  ASSERT_EQ(out.cols(), 17);
  EXPECT_TRUE((out.array() == 0.0).all());
  ev.induced_velocity(p.segments, Points(3, 0), out);
  EXPECT_EQ(out.cols(), 0);
  const auto f = make_evaluator(EvaluatorKind::Fmm, SegmentKernel{});
  EXPECT_EQ(f->name(), "fmm");
  EXPECT_LT(fmm_parameters(TreecodeOptions{1e-3}).order, fmm_parameters(TreecodeOptions{1e-9}).order);
}

}  // namespace

TEST(AutoEvaluator, TakesDirectSummationBelowTheBreakEvenAndTheFmmAbove) {
  std::mt19937 rng(99);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  auto cloud = [&](size_t ns, Eigen::Index nt, Segments& s, Points& t) {
    s.resize(ns);
    for (size_t i = 0; i < ns; ++i) {
      const Vec3 a(u01(rng), u01(rng), u01(rng));
      const Vec3 d(u01(rng) - 0.5, u01(rng) - 0.5, u01(rng) - 0.5);
      s.set(i, a, a + 0.05 * d, u01(rng) - 0.5, 0.001);
    }
    t.resize(3, nt);
    for (Eigen::Index i = 0; i < nt; ++i) t.col(i) = Vec3(u01(rng), u01(rng), u01(rng));
  };
  const SegmentKernel k{};
  const auto a = make_evaluator(EvaluatorKind::Auto, k);
  DirectEvaluator direct(k);
  FmmEvaluator fast(k);
  Segments s;
  Points t, va, vb;
  cloud(500, 400, s, t);  // 2e5 interactions: direct, bit for bit
  a->induced_velocity(s, t, va);
  direct.induced_velocity(s, t, vb);
  EXPECT_EQ((va - vb).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_GT(auto_break_even_interactions(1e-6), 2e5);
  EXPECT_LT(auto_break_even_interactions(1e-6), 6e8);
  cloud(40000, 15000, s, t);  // 6e8 interactions: the FMM, bit for bit
  a->induced_velocity(s, t, va);
  fast.induced_velocity(s, t, vb);
  EXPECT_EQ((va - vb).cwiseAbs().maxCoeff(), 0.0);
  EXPECT_EQ(a->name(), "auto");

  // The break-even follows the tolerance: 3.2e7 interactions take the FMM at 1e-3 (its work there
  // is a fraction of direct summation's), direct summation at 1e-6.
  EXPECT_GT(auto_break_even_interactions(1e-6), 4 * auto_break_even_interactions(1e-3));
  EXPECT_GT(auto_break_even_interactions(1e-9), 4 * auto_break_even_interactions(1e-6));
  // The measured crossings (interactions where the FMM becomes faster than direct summation on the
  // rotor-wake sweep, docs/performance.md, "Break-even of auto"): the rule sits within 0.9–2× of each,
  // above it where the crossing is least certain (direct summation is exact), and never so far
  // above that the FMM's gain is given away (the rule before took direct up to 20× past 1e-2's).
  const std::pair<double, double> crossings[] = {{1e-2, 6e5}, {1e-3, 1.5e6}, {1e-4, 1e7}, {1e-6, 1.2e8}, {1e-9, 1e9}};
  for (const auto& [tol, measured] : crossings) {
    EXPECT_GE(auto_break_even_interactions(tol), 0.9 * measured) << "tolerance " << tol;
    EXPECT_LE(auto_break_even_interactions(tol), 2.0 * measured) << "tolerance " << tol;
  }
  cloud(8000, 4000, s, t);
  AutoEvaluator loose(k, TreecodeOptions{1e-3}), tight(k, TreecodeOptions{1e-6});
  loose.induced_velocity(s, t, va);
  tight.induced_velocity(s, t, vb);
  EXPECT_EQ(loose.last_choice(), EvaluatorKind::Fmm);
  EXPECT_EQ(tight.last_choice(), EvaluatorKind::Direct);
  EXPECT_LT((va - vb).norm(), 1e-3 * vb.norm());
}

}  // namespace fastwake

namespace fastwake {

// "auto" above its break-even runs the FMM and checks its counted work; where the FMM counts more
// than direct summation (segments as long as the cloud: every cell overlaps every target), the next
// evaluations sum directly, until the interaction count has grown by kAutoRetryGrowth.
TEST(AutoEvaluator, FallsBackToDirectSummationWhereTheFmmCountsMoreWork) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  auto cloud = [&](size_t ns, Eigen::Index nt, double length, Segments& s, Points& t) {
    s.resize(ns);
    for (size_t i = 0; i < ns; ++i) {
      const Vec3 a(u01(rng), u01(rng), u01(rng));
      const Vec3 d(u01(rng) - 0.5, u01(rng) - 0.5, u01(rng) - 0.5);
      s.set(i, a, a + length * d, u01(rng) - 0.5, 0.001);
    }
    t.resize(3, nt);
    for (Eigen::Index i = 0; i < nt; ++i) t.col(i) = Vec3(u01(rng), u01(rng), u01(rng));
  };
  const SegmentKernel k{};
  TreecodeOptions o;
  o.tolerance = 1e-3;
  AutoEvaluator a(k, o, 1e6);
  DirectEvaluator direct(k);
  FmmEvaluator fmm(k, o);
  Segments s;
  Points t, va, vb;

  cloud(4000, 2000, 2.0, s, t);  // 8e6 interactions of long segments
  a.induced_velocity(s, t, va);
  ASSERT_EQ(a.last_choice(), EvaluatorKind::Fmm);
  fmm.induced_velocity(s, t, vb);
  EXPECT_EQ((va - vb).cwiseAbs().maxCoeff(), 0.0);
  const double pairs = 4000.0 * 2000.0;
  std::printf("long segments: FMM work / direct = %.2f\n", a.fmm().last_stats().work / pairs);
  EXPECT_GT(a.fmm().last_stats().work, kAutoWorkRatio * pairs);
  EXPECT_EQ(a.fmm_fallbacks(), 1);
  a.induced_velocity(s, t, va);  // the same size again: direct, bit for bit
  EXPECT_EQ(a.last_choice(), EvaluatorKind::Direct);
  direct.induced_velocity(s, t, vb);
  EXPECT_EQ((va - vb).cwiseAbs().maxCoeff(), 0.0);

  cloud(4000, 2400, 0.02, s, t);  // 1.2× the interactions: still below the retry point
  a.induced_velocity(s, t, va);
  EXPECT_EQ(a.last_choice(), EvaluatorKind::Direct);

  cloud(30000, 12000, 0.02, s, t);  // short segments, 45× the interactions: the FMM again, and it stays
  for (int call = 0; call < 2; ++call) {
    a.induced_velocity(s, t, va);
    EXPECT_EQ(a.last_choice(), EvaluatorKind::Fmm) << "call " << call;
  }
  std::printf("short segments: FMM work / direct = %.2f\n", a.fmm().last_stats().work / (30000.0 * 12000.0));
  EXPECT_LT(a.fmm().last_stats().work, kAutoWorkRatio * 30000.0 * 12000.0);
  EXPECT_EQ(a.fmm_fallbacks(), 1);
  EXPECT_EQ(a.fmm_calls(), 3);
  EXPECT_EQ(a.direct_calls(), 2);

  // Few targets (control points against a long wake): the FMM sums them directly itself, which is
  // not a fallback and leaves the FMM in place for the next large evaluation.
  AutoEvaluator b(k, o, 1e3);
  cloud(4000, 50, 2.0, s, t);
  b.induced_velocity(s, t, va);
  EXPECT_TRUE(b.fmm().last_stats().summed_directly);
  EXPECT_EQ(b.fmm_fallbacks(), 0);
}

}  // namespace fastwake

namespace fastwake {
namespace {

// A stretched wake in miniature: 60 % short segments, 40 % as long as the box, end to end, in the
// unit box with small cores; targets in the box.
Problem stretched_cloud(size_t n, Eigen::Index m, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u01(0.0, 1.0), g(-1.0, 1.0);
  Problem p;
  p.segments.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const Vec3 a(u01(rng), u01(rng), u01(rng));
    const double len = i % 5 < 3 ? 0.02 : 0.8;
    const Vec3 d = Vec3(u01(rng) - 0.5, u01(rng) - 0.5, u01(rng) - 0.5).normalized();
    p.segments.set(i, a, a + len * d, g(rng), 0.002);
  }
  p.targets.resize(3, m);
  for (Eigen::Index t = 0; t < m; ++t) p.targets.col(t) = Vec3(u01(rng), u01(rng), u01(rng));
  return p;
}

}  // namespace

// Cutting a segment into collinear pieces leaves the kernel's velocity unchanged (it depends on the
// distance from the line and the end-point cosines only): every core model, targets near the line,
// inside the core and on the cut points.
TEST(SegmentSplit, PiecesSumToTheSegmentForEveryCoreModel) {
  Problem p = stretched_cloud(300, 200, 3);
  for (int t = 0; t < 40; ++t) {  // on the line, at a cut point, and inside the core
    const size_t j = size_t(3 + 5 * t);
    const Vec3 a(p.segments.ax[j], p.segments.ay[j], p.segments.az[j]), b(p.segments.bx[j], p.segments.by[j], p.segments.bz[j]);
    p.targets.col(t) = a + (t % 2 ? 0.5 : 0.37) * (b - a) + (t % 4 < 2 ? 0.0 : 0.001) * (b - a).unitOrthogonal();
  }
  Segments cut;
  const long added = split_long_segments(p.segments, 0.1, cut);
  EXPECT_EQ(added, long(cut.size() - p.segments.size()));
  EXPECT_GT(added, 600);  // 120 segments of 0.8 → 8 pieces each
  EXPECT_LE(longest_segment(cut), 0.1 * (1 + 1e-12));
  for (CoreModel model : {CoreModel::Singular, CoreModel::Vatistas, CoreModel::Rankine, CoreModel::CutOff}) {
    const SegmentKernel k{model, 2};
    Points whole, pieces;
    DirectEvaluator(k).induced_velocity(p.segments, p.targets, whole);
    DirectEvaluator(k).induced_velocity(cut, p.targets, pieces);
    const double scale = whole.cwiseAbs().maxCoeff();
    EXPECT_LT((whole - pieces).cwiseAbs().maxCoeff(), 1e-12 * scale) << to_string(model);
  }
}

// source_tree() takes the split length from the unsplit tree's median leaf extent without building
// that tree: the same number, bit for bit, as the tree gives, for several leaf sizes.
TEST(SegmentSplit, MedianLeafExtentWithoutTheTreeIsTheTreesValue) {
  for (const Problem& p : {stretched_cloud(3000, 10, 5), rotor_helices(300, 6), random_cloud(2500, 10, 7)}) {
    for (int leaf : {1, 8, 48, 5000}) {
      const double from_tree = median_leaf_extent(Octree(p.segments, leaf));
      EXPECT_EQ(median_leaf_extent(p.segments, leaf), from_tree) << p.segments.size() << " segments, leaf " << leaf;
      if (leaf > 1 && leaf < 1000) {  // one midpoint per leaf has no extent
        EXPECT_GT(from_tree, 0.0);
      }
    }
  }
  EXPECT_EQ(median_leaf_extent(Segments{}, 8), 0.0);
}

// On long segments the split keeps the FMM within its tolerance; it is off by default, and where no
// segment is long (the helices) it changes nothing. (On this small, dense cloud it adds work: the
// printed counts; docs/performance.md has the wake where it pays.)
TEST(SegmentSplit, KeepsTheFmmWithinTheToleranceAndIsOffByDefault) {
  const SegmentKernel k{};
  const Problem p = stretched_cloud(6000, 3000, 11);
  const Points ref = direct(k, p);
  TreecodeOptions on, off;
  on.tolerance = off.tolerance = 1e-4;
  EXPECT_EQ(off.segment_split, 0.0);
  on.segment_split = 2;
  FmmStats st_on, st_off;
  const double e_on = rel_l2(fmm(k, p, on, &st_on), ref), e_off = rel_l2(fmm(k, p, off, &st_off), ref);
  std::printf("stretched cloud: split %ld pieces, work %.3g -> %.3g (direct %.3g), error %.2e -> %.2e\n",
              st_on.split_pieces, st_off.work, st_on.work, 6000.0 * 3000, e_off, e_on);
  EXPECT_GT(st_on.split_pieces, 0);
  EXPECT_EQ(st_off.split_pieces, 0);
  EXPECT_LT(e_on, on.tolerance);
  EXPECT_LT(e_off, off.tolerance);

  const Problem h = rotor_helices(400, 22);
  FmmStats st_h;
  fmm(k, h, on, &st_h);
  EXPECT_EQ(st_h.split_pieces, 0);
}

// The core of a segment's law depends on the target's distance h from the segment's LINE, so the
// pieces of a cut segment share it. A target within a core radius of a long segment sums its near
// pieces with the core and takes the far pieces of the same line as singular multipoles, which
// miss the core factor on them (fmm/treecode.hpp, cut_core_factor). Long segments through a dense
// cloud, targets at 0.2…2 rc from their lines, every other error source (the order) far below the
// tolerance: the worst of those targets stays within it. (The rule itself: Acceptance's test
// below; on the long-wake case's step-900 wake the core rule alone left 1.9e-6 at 1e-6.)
TEST(SegmentSplit, CutPiecesKeepTheCoreOfTheirLine) {
  const SegmentKernel k{};
  Problem p = testing::random_cloud(8000, 0, 41);
  const double rc = 0.002;  // every core: cut pieces are longer than the cut core reach rc/(2√tol) at these tolerances
  for (double& r : p.segments.rc) r = rc;
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Vec3> near;
  for (int l = 0; l < 24; ++l) {
    const Vec3 a(u(rng), u(rng), -1.5), b(u(rng), u(rng), 2.5);  // length ≈ 4, through the cloud
    const size_t i = p.segments.size();
    p.segments.resize(i + 1);
    p.segments.set(i, a, b, 1.0 + u(rng), rc);
    const Vec3 t = (b - a).normalized(), n = t.cross(Vec3(1, 0, 0)).normalized(), m = t.cross(n);
    for (int j = 0; j < 20; ++j) {
      const double h = rc * (0.2 + 1.8 * u(rng)), phi = 2 * kPi * u(rng);
      near.push_back(a + (b - a) * (0.4 + 0.2 * u(rng)) + h * (std::cos(phi) * n + std::sin(phi) * m));
    }
  }
  p.targets.resize(3, Eigen::Index(near.size()) + 2000);
  for (size_t j = 0; j < near.size(); ++j) p.targets.col(Eigen::Index(j)) = near[j];
  for (Eigen::Index j = Eigen::Index(near.size()); j < p.targets.cols(); ++j) p.targets.col(j) = Vec3(u(rng), u(rng), u(rng));
  const Points ref = testing::direct(k, p);
  for (double tol : {1e-3, 1e-4}) {
    TreecodeOptions o;
    o.tolerance = tol;
    o.order = 12;  // multipoles far more accurate than the tolerance: what is left is the cores' error
    o.segment_split = 1;
    FmmEvaluator ev(k, o);
    Points got;
    ev.induced_velocity(p.segments, p.targets, got);
    double worst = 0;
    for (size_t j = 0; j < near.size(); ++j) {
      const auto c = Eigen::Index(j);
      worst = std::max(worst, (got.col(c) - ref.col(c)).norm() / ref.col(c).norm());
    }
    std::printf("lines through a cloud: tolerance %.0e, %ld pieces added, worst relative error near the lines %.2e\n",
                tol, ev.last_stats().split_pieces, worst);
    EXPECT_GT(ev.last_stats().split_pieces, 0);
    EXPECT_LT(worst, tol);
    EXPECT_LT(testing::rel_l2(got, ref), tol);
  }
}

// The source tree makes the pieces of cut segments in tree order directly: the same tree, bit for
// bit, as the tree over split_long_segments' copy, and each piece knows its segment.
TEST(SegmentSplit, TreeOverPiecesIsTheTreeOverTheCutCopy) {
  const Problem p = stretched_cloud(3000, 10, 12);
  for (double factor : {1.0, 3.0}) {
    const double length = factor * median_leaf_extent(p.segments, 16);
    Segments cut;
    std::vector<int> origin;
    const long added = split_long_segments(p.segments, length, cut, &origin);
    ASSERT_GT(added, 0);
    const Octree ref(cut, 16);
    std::vector<int> source;
    long pieces = 0;
    const Octree tree = source_tree(p.segments, 16, factor, &pieces, &source);
    EXPECT_EQ(pieces, added);
    ASSERT_EQ(tree.cells().size(), ref.cells().size());
    EXPECT_EQ(tree.order(), ref.order());
    using Array = std::vector<double> Segments::*;
    for (Array m : {&Segments::ax, &Segments::ay, &Segments::az, &Segments::bx, &Segments::by, &Segments::bz,
                    &Segments::gamma, &Segments::rc})
      EXPECT_EQ(tree.segments().*m, ref.segments().*m);
    long mismatched = 0, cut_cells = 0;
    for (size_t c = 0; c < ref.cells().size(); ++c) {
      const OctreeCell &a = tree.cells()[c], &b = ref.cells()[c];
      mismatched += !(a.centre == b.centre && a.radius == b.radius && a.rc_max == b.rc_max && a.begin == b.begin &&
                      a.end == b.end && a.first_child == b.first_child && a.child_count == b.child_count);
      cut_cells += a.rc_cut > 0;
    }
    EXPECT_EQ(mismatched, 0);
    EXPECT_GT(cut_cells, 0);
    EXPECT_EQ(tree.cells()[0].rc_cut, tree.cells()[0].rc_max);  // the root holds cut pieces
    for (size_t k = 0; k < source.size(); ++k)
      ASSERT_EQ(source[k], origin[static_cast<size_t>(ref.order()[k])]) << "piece " << k;
  }
}

// The acceptance with the block's targets: never accepts a cell that some target sees at a ratio
// r_cell / |x − centre| of θ or more, accepts every cell the ball accepts, and more.
TEST(Acceptance, TheBlocksTargetsAcceptMoreThanTheirBallAndStayWithinTheta) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Acceptance mac{0.6, 0.0, 0};
  long by_ball = 0, by_points = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    alignas(64) double x[kTargetBlock], y[kTargetBlock], z[kTargetBlock];
    Vec3 lo = Vec3::Constant(INFINITY), hi = -lo;
    for (int t = 0; t < kTargetBlock; ++t) {
      x[t] = 0.3 * u(rng);
      y[t] = 0.3 * u(rng);
      z[t] = 0.3 * u(rng);
      lo = lo.cwiseMin(Vec3(x[t], y[t], z[t]));
      hi = hi.cwiseMax(Vec3(x[t], y[t], z[t]));
    }
    TargetSphere ball{0.5 * (lo + hi), 0.0};
    for (int t = 0; t < kTargetBlock; ++t) ball.radius = std::max(ball.radius, (Vec3(x[t], y[t], z[t]) - ball.centre).norm());
    TargetSphere points = ball;
    points.x = x;
    points.y = y;
    points.z = z;
    OctreeCell c;
    c.centre = Vec3(u(rng), u(rng), u(rng)) * 1.5;
    c.radius = 0.4 * (1 + u(rng));
    const bool b = mac.far(c, ball), p = mac.far(c, points);
    by_ball += b;
    by_points += p;
    if (b) {
      EXPECT_TRUE(p);
    }
    for (int t = 0; t < kTargetBlock && p; ++t) EXPECT_LT(c.radius, mac.theta * (c.centre - Vec3(x[t], y[t], z[t])).norm());
  }
  std::printf("acceptance: %ld cells by the ball, %ld by the targets of 20000\n", by_ball, by_points);
  EXPECT_GT(by_points, by_ball + by_ball / 20);

  // Cut pieces keep their own core rule: a cell whose pieces' cores reach the block is not far,
  // though its whole segments' core rule alone would let it be.
  const SegmentKernel vatistas{};
  const double tol = 1e-4, rc = 0.01;
  const Acceptance cored{0.6, core_distance_factor(vatistas, tol / 30), 0, cut_core_factor(vatistas, tol)};
  EXPECT_EQ(cut_core_factor(vatistas, tol), 50.0);
  EXPECT_EQ(cut_core_factor(SegmentKernel{CoreModel::Singular, 2}, tol), 0.0);
  OctreeCell c;
  c.radius = 0.05;
  c.rc_max = rc;
  TargetSphere at_origin{Vec3::Zero(), 0.0};
  c.centre = Vec3(0.05 + 30 * rc + 0.1, 0, 0);  // 30 rc + 0.1 clear of the cell: past the core rule's 19.7 rc
  EXPECT_TRUE(cored.far(c, at_origin));
  c.rc_cut = rc;  // the same cell holding cut pieces: within their 50 rc
  EXPECT_FALSE(cored.far(c, at_origin));
  c.centre = Vec3(0.05 + 50 * rc + 0.1, 0, 0);
  EXPECT_TRUE(cored.far(c, at_origin));
}

}  // namespace fastwake
