// An evaluation split over processes (TargetShare, fmm/evaluator.hpp; docs/mpi.md): each part
// sums its own targets and the parts' arrays are added, so every part must end with the bits of
// the whole evaluation, for every evaluator, through induced_velocity and plans, and "auto" must
// make the same choices as in one process (its counts are summed too). The parts here are threads
// of this process whose sum_over_parts meets at a barrier, as MPI_Allreduce does for ranks; the
// runs under mpirun are the ctest entries mpi.* (tests/mpi/same_loads.sh).
#include <gtest/gtest.h>

#include <barrier>
#include <mutex>
#include <thread>

#include "fast_evaluator_problems.hpp"
#include "fmm/fmm.hpp"
#include "fmm/treecode.hpp"

namespace fastwake {
namespace {

using namespace fastwake::testing;

// `parts` threads, each a part; sum() adds every part's array into one and gives each the total
// (in part order, so the sum is the same whatever the threads' timing).
class ThreadParts {
 public:
  explicit ThreadParts(int parts) : parts_(parts), arrays_(static_cast<size_t>(parts)), meet_(parts) {}
  TargetShare share(int part) {
    return TargetShare{part, parts_, [this, part](double* data, size_t n) { sum(part, data, n); }};
  }
  template <class F>
  void run(F&& f) {
    std::vector<std::thread> threads;
    for (int k = 0; k < parts_; ++k) threads.emplace_back([&f, k] { f(k); });
    for (auto& t : threads) t.join();
  }

 private:
  void sum(int part, double* data, size_t n) {
    arrays_[static_cast<size_t>(part)].assign(data, data + n);
    meet_.arrive_and_wait();
    for (size_t i = 0; i < n; ++i) {
      double s = 0;
      for (const auto& a : arrays_) s += a[i];
      data[i] = s;
    }
    meet_.arrive_and_wait();  // nobody overwrites its array before all have read
  }
  int parts_;
  std::vector<std::vector<double>> arrays_;
  std::barrier<> meet_;
};

void expect_parts_give_the_whole(EvaluatorKind kind, const Problem& p, const TreecodeOptions& o, int parts) {
  const SegmentKernel kernel{CoreModel::Vatistas, 2};
  Points whole;
  make_evaluator(kind, kernel, &o)->induced_velocity(p.segments, p.targets, whole);
  ThreadParts world(parts);
  std::vector<Points> got(static_cast<size_t>(parts)), planned(static_cast<size_t>(parts));
  world.run([&](int k) {
    const auto e = make_evaluator(kind, kernel, &o);
    e->set_share(world.share(k));
    e->induced_velocity(p.segments, p.targets, got[static_cast<size_t>(k)]);
    e->plan(p.segments, p.targets)->apply(p.segments.gamma.data(), planned[static_cast<size_t>(k)]);
  });
  for (int k = 0; k < parts; ++k) {
    EXPECT_TRUE(got[static_cast<size_t>(k)] == whole)
        << to_string(kind) << ", part " << k << " of " << parts << ": max difference "
        << (got[static_cast<size_t>(k)] - whole).cwiseAbs().maxCoeff();
    EXPECT_TRUE(planned[static_cast<size_t>(k)] == whole) << to_string(kind) << ", plan, part " << k << " of " << parts;
  }
  EXPECT_GT(whole.cwiseAbs().maxCoeff(), 0.0);
}

TEST(Share, EveryEvaluatorSplitOverPartsGivesTheWholeBits) {
  const Problem p = rotor_helices(36, 3);
  TreecodeOptions o;
  o.tolerance = 1e-4;
  for (EvaluatorKind kind : {EvaluatorKind::Direct, EvaluatorKind::Treecode, EvaluatorKind::Fmm})
    for (int parts : {2, 3}) expect_parts_give_the_whole(kind, p, o, parts);
}

TEST(Share, CutSegmentsAndFewTargetsToo) {
  // Long segments cut into pieces (segment_split), and an FMM call with so few targets that it
  // sums directly inside.
  Problem p = random_cloud(6000, 2000, 11);
  TreecodeOptions o;
  o.tolerance = 1e-3;
  o.segment_split = 1;
  expect_parts_give_the_whole(EvaluatorKind::Fmm, p, o, 2);
  Problem few = random_cloud(6000, 40, 12);
  expect_parts_give_the_whole(EvaluatorKind::Fmm, few, o, 2);
}

TEST(Share, AutoMakesTheSameChoicesInEveryPart) {
  // "auto" decides by the FMM's counted work: a part that saw only its own counts would choose
  // differently from the whole; summed counts keep the choices, and so the bits, of one process.
  const Problem p = rotor_helices(36, 5);
  TreecodeOptions o;
  o.tolerance = 1e-3;
  const SegmentKernel kernel{CoreModel::Vatistas, 2};
  AutoEvaluator alone(kernel, o, 0.0);
  Points whole;
  alone.induced_velocity(p.segments, p.targets, whole);
  ThreadParts world(2);
  std::vector<Points> got(2);
  std::vector<std::vector<double>> states(2);
  world.run([&](int k) {
    AutoEvaluator e(kernel, o, 0.0);
    e.set_share(world.share(k));
    e.induced_velocity(p.segments, p.targets, got[static_cast<size_t>(k)]);
    states[static_cast<size_t>(k)] = e.state();
    EXPECT_EQ(e.fmm().last_stats().near_pairs, alone.fmm().last_stats().near_pairs) << "part " << k;
  });
  for (int k = 0; k < 2; ++k) {
    EXPECT_TRUE(got[static_cast<size_t>(k)] == whole) << "part " << k;
    EXPECT_EQ(states[static_cast<size_t>(k)], alone.state()) << "part " << k;
  }
  EXPECT_EQ(alone.fmm_calls(), 1);
}

TEST(Share, APartSumsOnlyItsOwnTargets) {
  // Without the parts' sum each part holds its own targets' velocities and zeros elsewhere; the
  // parts together cover every target once (no target summed twice, none left out).
  const Problem p = rotor_helices(36, 7);
  TreecodeOptions o;
  o.tolerance = 1e-4;
  const SegmentKernel kernel{CoreModel::Vatistas, 2};
  for (EvaluatorKind kind : {EvaluatorKind::Direct, EvaluatorKind::Treecode, EvaluatorKind::Fmm}) {
    Points whole;
    make_evaluator(kind, kernel, &o)->induced_velocity(p.segments, p.targets, whole);
    Points total = Points::Zero(3, whole.cols());
    Eigen::Index owned0 = 0;
    for (int k = 0; k < 2; ++k) {
      const auto e = make_evaluator(kind, kernel, &o);
      e->set_share(TargetShare{k, 2, [](double*, size_t) {}});  // no sum: this part's own values
      Points mine;
      e->induced_velocity(p.segments, p.targets, mine);
      for (Eigen::Index j = 0; j < mine.cols(); ++j) {
        const bool has = mine.col(j).cwiseAbs().maxCoeff() > 0;
        if (k == 0) owned0 += has;
        if (has) {
          EXPECT_TRUE(total.col(j).isZero(0)) << to_string(kind) << ": target " << j << " summed by both parts";
        }
      }
      total += mine;
    }
    EXPECT_TRUE(total == whole) << to_string(kind);
    EXPECT_GT(owned0, whole.cols() / 5) << to_string(kind) << ": part 0 owns too few targets";
    EXPECT_LT(owned0, whole.cols() * 4 / 5) << to_string(kind) << ": part 0 owns too many targets";
  }
}

}  // namespace
}  // namespace fastwake
