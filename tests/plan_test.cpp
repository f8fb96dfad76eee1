// The plan/apply split of the evaluators (fmm/evaluator.hpp, EvaluationPlan): a plan made from the
// geometry alone and applied to circulations gives bit for bit what one induced_velocity() call
// gives for the same segments with those circulations, for every evaluator, at every apply (the
// second apply must not keep the first's Γ), with long segments cut into pieces (each piece must
// take its own segment's Γ) and through the matrix-free GMRES product.
#include <gtest/gtest.h>

#include <random>

#include "fast_evaluator_problems.hpp"
#include "fmm/fmm.hpp"
#include "fmm/treecode.hpp"
#include "solvers/linear.hpp"

namespace fastwake {
namespace {

using namespace fastwake::testing;

std::vector<double> random_gamma(size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> g(-1.0, 1.0);
  std::vector<double> out(n);
  for (double& x : out) x = g(rng);
  return out;
}

// The plan of `p`'s geometry (its Γ zeroed first, so the plan cannot be reading them), applied to
// two sets of circulations, against a fresh evaluator's induced_velocity with each set.
void expect_plan_matches_calls(EvaluatorKind kind, const Problem& p, const TreecodeOptions& o) {
  const SegmentKernel kernel{CoreModel::Vatistas, 2};
  Segments geometry = p.segments;
  std::fill(geometry.gamma.begin(), geometry.gamma.end(), 0.0);
  const auto planner = make_evaluator(kind, kernel, &o);
  const auto plan = planner->plan(geometry, p.targets);
  for (unsigned seed : {1u, 2u}) {
    Segments with = p.segments;
    with.gamma = random_gamma(with.size(), seed);
    Points expected, got;
    make_evaluator(kind, kernel, &o)->induced_velocity(with, p.targets, expected);
    plan->apply(with.gamma.data(), got);
    ASSERT_EQ(got.cols(), expected.cols());
    EXPECT_TRUE(got == expected) << to_string(kind) << ", apply " << seed << ": max difference "
                                 << (got - expected).cwiseAbs().maxCoeff() << " of " << expected.cwiseAbs().maxCoeff();
    EXPECT_GT(expected.cwiseAbs().maxCoeff(), 0.0);
  }
}

TEST(Plan, EveryEvaluatorsPlanGivesTheBitsOfItsCalls) {
  const Problem p = random_cloud(20000, 3000, 7);
  TreecodeOptions o;
  o.tolerance = 1e-6;
  for (EvaluatorKind k : {EvaluatorKind::Direct, EvaluatorKind::Treecode, EvaluatorKind::Fmm, EvaluatorKind::Auto})
    expect_plan_matches_calls(k, p, o);
}

TEST(Plan, AutoTakesTheFmmAboveItsBreakEven) {
  // With a break-even of 0 every apply of auto's plan goes to the FMM plan.
  const Problem p = rotor_helices(2000, 3);
  TreecodeOptions o;
  o.tolerance = 1e-3;  // the FMM counts far less work than direct here: no fallback to direct
  AutoEvaluator a(SegmentKernel{CoreModel::Vatistas, 2}, o, 0.0);
  const auto plan = a.plan(p.segments, p.targets);
  Points u;
  plan->apply(p.segments.gamma.data(), u);
  plan->apply(p.segments.gamma.data(), u);
  EXPECT_EQ(a.fmm_calls(), 2);
  EXPECT_EQ(a.direct_calls(), 0);
}

TEST(Plan, CutSegmentsTakeTheirOwnCirculation) {
  // A few segments far longer than the leaves: the FMM's source tree cuts them into pieces, and
  // every piece must carry the Γ of the segment it came from.
  Problem p = random_cloud(20000, 3000, 11);
  for (double& r : p.segments.rc) r = 0.001;  // cut pieces must be longer than their core reach (rc/(2√tol))
  for (size_t i = 0; i < 40; ++i) p.segments.set(i, Vec3(0, 0.025 * i, 0.5), Vec3(1, 0.025 * i, 0.5), 1.0, 0.001);
  TreecodeOptions o;
  o.tolerance = 1e-4;
  o.segment_split = 1;
  FmmEvaluator fmm(SegmentKernel{CoreModel::Vatistas, 2}, o);
  Points u;
  fmm.induced_velocity(p.segments, p.targets, u);
  ASSERT_GT(fmm.last_stats().split_pieces, 0) << "the test needs segments that the tree cuts";
  expect_plan_matches_calls(EvaluatorKind::Fmm, p, o);
  // And against direct summation (independent of the FMM's plan): a piece holding another
  // segment's Γ would be off by O(1), not by the tolerance.
  Segments geometry = p.segments;
  std::fill(geometry.gamma.begin(), geometry.gamma.end(), 0.0);
  Points ref;
  DirectEvaluator(SegmentKernel{CoreModel::Vatistas, 2}).induced_velocity(p.segments, p.targets, ref);
  fmm.plan(geometry, p.targets)->apply(p.segments.gamma.data(), u);
  const double err = (u - ref).norm() / ref.norm();
  EXPECT_LT(err, 10 * o.tolerance) << "relative L2 error of the planned FMM against direct summation";
}

TEST(Plan, AReusedFmmKeepsNothingOfItsLastGeometry) {
  // FmmEvaluator keeps its last plan's memory for the next call; nothing else may carry over.
  const Problem big = random_cloud(20000, 3000, 13), small = random_cloud(3000, 2000, 17);
  FmmEvaluator fmm(SegmentKernel{CoreModel::Vatistas, 2}, TreecodeOptions{});
  Points u, fresh;
  fmm.induced_velocity(big.segments, big.targets, u);
  fmm.induced_velocity(small.segments, small.targets, u);
  FmmEvaluator(SegmentKernel{CoreModel::Vatistas, 2}, TreecodeOptions{}).induced_velocity(small.segments, small.targets, fresh);
  EXPECT_TRUE(u == fresh);
  fmm.induced_velocity(Segments{}, small.targets, u);
  ASSERT_EQ(u.cols(), small.targets.cols());
  EXPECT_EQ(u.cwiseAbs().maxCoeff(), 0.0) << "no segments, no velocity";
}

TEST(Plan, MatrixFreeProductIsTheFastEvaluatorsSum) {
  // InfluenceOperator plans once; its products must still follow x (two different x in a row).
  const Problem p = random_cloud(4000, 600, 5);
  VortexSystem sys;
  sys.nodes.resize(3, static_cast<Eigen::Index>(2 * p.segments.size()));
  for (size_t i = 0; i < p.segments.size(); ++i) {
    sys.nodes.col(static_cast<Eigen::Index>(2 * i)) = Vec3(p.segments.ax[i], p.segments.ay[i], p.segments.az[i]);
    sys.nodes.col(static_cast<Eigen::Index>(2 * i + 1)) = Vec3(p.segments.bx[i], p.segments.by[i], p.segments.bz[i]);
    sys.segments.push_back({static_cast<int>(2 * i), static_cast<int>(2 * i + 1), static_cast<int>(i), -1, 0});
  }
  sys.num_bound_rings = sys.num_rings = static_cast<int>(p.segments.size());
  std::vector<int> col(p.segments.size());
  for (size_t i = 0; i < col.size(); ++i) col[i] = static_cast<int>(i);
  Points normals = Points::Zero(3, p.targets.cols());
  normals.row(2).setOnes();
  FmmEvaluator fmm(SegmentKernel{CoreModel::Vatistas, 2}, TreecodeOptions{});
  InfluenceOperator op(fmm, sys, col, p.targets, normals, 0.0, 0.0);
  for (unsigned seed : {3u, 4u}) {
    const std::vector<double> g = random_gamma(p.segments.size(), seed);
    Eigen::VectorXd x = Eigen::Map<const Eigen::VectorXd>(g.data(), static_cast<Eigen::Index>(g.size())), y;
    op.apply(x, y);
    Segments s = p.segments;
    s.gamma = g;
    std::fill(s.rc.begin(), s.rc.end(), 0.0);
    Points u;
    FmmEvaluator(SegmentKernel{CoreModel::Vatistas, 2}, TreecodeOptions{}).induced_velocity(s, p.targets, u);
    EXPECT_TRUE(y == u.row(2).transpose()) << "product " << seed;
  }
}

}  // namespace
}  // namespace fastwake
