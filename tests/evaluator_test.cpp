// Tests of the direct velocity evaluator (fmm/evaluator.hpp): it must match a plain loop over the
// shared SegmentKernel (same summation order per target) to rounding, be bit-identical for any thread count,
// and handle empty inputs.
#include "fmm/evaluator.hpp"

#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

namespace fastwake {
namespace {

// Random segments of length ≲ 0.5 in the unit box, circulations of both signs, core radii up to
// 0.05 (so a fair share of targets sits inside some core).
Segments random_segments(size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> box(0.0, 1.0), step(-0.25, 0.25), g(-2.0, 2.0), rc(0.0, 0.05);
  Segments s;
  s.resize(n);
  for (size_t i = 0; i < n; ++i) {
    const Vec3 a(box(rng), box(rng), box(rng));
    const Vec3 b = a + Vec3(step(rng), step(rng), step(rng));
    s.set(i, a, b, g(rng), rc(rng));
  }
  return s;
}

Points random_targets(Eigen::Index m, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> box(-0.2, 1.2);
  Points x(3, m);
  for (Eigen::Index t = 0; t < m; ++t) x.col(t) = Vec3(box(rng), box(rng), box(rng));
  return x;
}

// The reference: for each target, sum SegmentKernel::velocity over the segments in index order.
Points loop_reference(const SegmentKernel& k, const Segments& s, const Points& targets) {
  Points out(3, targets.cols());
  for (Eigen::Index t = 0; t < targets.cols(); ++t) {
    Vec3 u = Vec3::Zero();
    for (size_t j = 0; j < s.size(); ++j)
      u += k.velocity(targets.col(t), Vec3(s.ax[j], s.ay[j], s.az[j]), Vec3(s.bx[j], s.by[j], s.bz[j]),
                      s.gamma[j], s.rc[j]);
    out.col(t) = u;
  }
  return out;
}

std::vector<SegmentKernel> kernels() {
  std::vector<SegmentKernel> ks;
  for (CoreModel m : {CoreModel::Singular, CoreModel::Vatistas, CoreModel::Rankine, CoreModel::CutOff}) {
    SegmentKernel k;
    k.model = m;
    ks.push_back(k);
  }
  SegmentKernel v1, v3;
  v1.vatistas_n = 1;
  v3.vatistas_n = 3;
  ks.push_back(v1);
  ks.push_back(v3);
  return ks;
}

// Restores the OpenMP thread count on scope exit so one test cannot leak its setting.
struct ThreadCountGuard {
  int saved = omp_get_max_threads();
  ~ThreadCountGuard() { omp_set_num_threads(saved); }
};

TEST(DirectEvaluator, MatchesLoopOverSegmentKernel) {
  const Segments s = random_segments(300, 11);
  Points targets = random_targets(257, 12);
  // Some targets exactly on segment end points, mid-points and line extensions (zero contributions).
  for (int t = 0; t < 5; ++t) {
    const Vec3 a(s.ax[t], s.ay[t], s.az[t]), b(s.bx[t], s.by[t], s.bz[t]);
    targets.col(5 * t + 0) = a;
    targets.col(5 * t + 1) = b;
    targets.col(5 * t + 2) = 0.5 * (a + b);
    targets.col(5 * t + 3) = a + 2.0 * (b - a);
  }
  for (const SegmentKernel& k : kernels()) {
    DirectEvaluator ev(k);
    EXPECT_EQ(ev.kernel().model, k.model);
    Points out;
    ev.induced_velocity(s, targets, out);
    ASSERT_EQ(out.rows(), 3);
    ASSERT_EQ(out.cols(), targets.cols());
    const Points ref = loop_reference(k, s, targets);
    for (Eigen::Index t = 0; t < targets.cols(); ++t) {
      ASSERT_TRUE(out.col(t).allFinite()) << "target " << t;
      ASSERT_GT(ref.col(t).norm(), 0.0) << "target " << t;
      // The SIMD kernel differs from SegmentKernel::velocity by a few ulp per pair (tests/p2p_test.cpp),
      // so the difference of the sums is relative to the sum of the contributions' magnitudes, not to
      // the magnitude of their (partly cancelling) sum. Measured worst: 8.6e-16 (AVX-512).
      double magnitudes = 0;
      for (size_t j = 0; j < s.size(); ++j)
        magnitudes += k.velocity(targets.col(t), Vec3(s.ax[j], s.ay[j], s.az[j]), Vec3(s.bx[j], s.by[j], s.bz[j]),
                                 s.gamma[j], s.rc[j])
                          .norm();
      EXPECT_LE((out.col(t) - ref.col(t)).norm(), 1e-14 * magnitudes)
          << to_string(k.model) << " n=" << k.vatistas_n << " target " << t << ": " << out.col(t).transpose()
          << " vs " << ref.col(t).transpose();
    }
  }
}

// Each target's sum runs over the sources in the same order whatever the thread count, so 1 and 2
// threads must give the same bits (an odd target count so the static split is uneven).
TEST(DirectEvaluator, BitIdenticalForOneAndTwoThreads) {
  ThreadCountGuard guard;
  const Segments s = random_segments(400, 21);
  const Points targets = random_targets(1001, 22);
  DirectEvaluator ev{SegmentKernel{}};
  Points one, two;
  omp_set_num_threads(1);
  ev.induced_velocity(s, targets, one);
  omp_set_num_threads(2);
  ev.induced_velocity(s, targets, two);
  ASSERT_EQ(one.cols(), two.cols());
  long differing = 0;
  for (Eigen::Index t = 0; t < one.cols(); ++t)
    for (int c = 0; c < 3; ++c)
      if (one(c, t) != two(c, t)) ++differing;  // exact comparison on purpose
  EXPECT_EQ(differing, 0) << "components differing between 1 and 2 threads";
  EXPECT_GT(one.norm(), 0.0);
}

// Long source sets run in chunks of 8,192 segments (fmm/evaluator.cpp): 20,001 segments make two
// full chunks and a partial one. Every chunk must count once, in order, against the reference loop,
// and with 1 and 2 threads alike.
TEST(DirectEvaluator, SourceChunksCoverEverySegmentOnce) {
  ThreadCountGuard guard;
  const Segments s = random_segments(20001, 31);
  const Points targets = random_targets(37, 32);
  const SegmentKernel k{};
  DirectEvaluator ev(k);
  Points one, two;
  omp_set_num_threads(1);
  ev.induced_velocity(s, targets, one);
  omp_set_num_threads(2);
  ev.induced_velocity(s, targets, two);
  EXPECT_EQ((one - two).cwiseAbs().maxCoeff(), 0.0);
  const Points ref = loop_reference(k, s, targets);
  for (Eigen::Index t = 0; t < targets.cols(); ++t) {
    double magnitudes = 0;
    for (size_t j = 0; j < s.size(); ++j)
      magnitudes += k.velocity(targets.col(t), Vec3(s.ax[j], s.ay[j], s.az[j]), Vec3(s.bx[j], s.by[j], s.bz[j]),
                               s.gamma[j], s.rc[j])
                        .norm();
    // As above: a few ulp per pair (the last chunk alone is ≈ 18 % of the magnitudes, far above this).
    EXPECT_LE((one.col(t) - ref.col(t)).norm(), 1e-14 * magnitudes) << "target " << t;
  }
}

TEST(DirectEvaluator, EmptySegmentSetGivesZeros) {
  const Segments none;
  const Points targets = random_targets(17, 3);
  // Pre-filled with NaN of the wrong size: the evaluator must resize and overwrite.
  Points out = Points::Constant(3, 4, std::numeric_limits<double>::quiet_NaN());
  DirectEvaluator ev;
  ev.induced_velocity(none, targets, out);
  ASSERT_EQ(out.cols(), 17);
  EXPECT_TRUE((out.array() == 0.0).all()) << out;
}

TEST(DirectEvaluator, EmptyTargetSetGivesEmptyResult) {
  const Segments s = random_segments(10, 4);
  Points out = Points::Ones(3, 5);
  DirectEvaluator ev;
  ev.induced_velocity(s, Points(3, 0), out);
  EXPECT_EQ(out.cols(), 0);
}

// Result overwrites, never accumulates into, what `out` held.
TEST(DirectEvaluator, OverwritesOutput) {
  const Segments s = random_segments(50, 5);
  const Points targets = random_targets(40, 6);
  DirectEvaluator ev;
  Points fresh, reused = Points::Constant(3, 40, 123.0);
  ev.induced_velocity(s, targets, fresh);
  ev.induced_velocity(s, targets, reused);
  EXPECT_EQ(fresh, reused);
}

TEST(Evaluator, FactoryBuildsDirectWithItsKernel) {
  SegmentKernel k;
  k.model = CoreModel::Rankine;
  const auto ev = make_evaluator(EvaluatorKind::Direct, k);
  ASSERT_NE(ev, nullptr);
  EXPECT_EQ(ev->name(), "direct");
  const Segments s = random_segments(30, 7);
  const Points targets = random_targets(20, 8);
  Points a, b;
  ev->induced_velocity(s, targets, a);
  DirectEvaluator(k).induced_velocity(s, targets, b);
  EXPECT_EQ(a, b);
}

TEST(Evaluator, KindNamesRoundTrip) {
  for (EvaluatorKind k : {EvaluatorKind::Direct, EvaluatorKind::Treecode, EvaluatorKind::Fmm})
    EXPECT_EQ(enum_from_string<EvaluatorKind>(to_string(k)), k);
  EXPECT_FALSE(enum_from_string<EvaluatorKind>("Direct").has_value());
}

}  // namespace
}  // namespace fastwake
