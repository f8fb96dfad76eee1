// What the plan/apply split of the evaluators saves (fmm/evaluator.hpp, EvaluationPlan): GMRES
// with the matrix-free fast product on a closed sphere, each solve once with the evaluator's plan
// made once per solve and applied to every product ("plan"), and once with every product building
// its trees again ("replan": the evaluator behind an adapter that offers no plan, which is what
// every product did before the split). Both run in the same process on the same system, so their
// ratio is measured on the same machine state; the two solutions are compared bit for bit.
//
//   plan_reuse [--benchmark_repetitions=3]   (6·52² = 16,224 panels; the argument k: tolerance 10^−k,
//                                             GMRES to the same tolerance, as a case's default would)
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <cstdlib>
#include <memory>

#include "core/closed_body.hpp"
#include "core/generators.hpp"
#include "fmm/fmm.hpp"
#include "solvers/circulation_solver.hpp"
#include "solvers/near_field.hpp"

using namespace fastwake;

namespace {

/// The wrapped evaluator without a plan of its own: VelocityEvaluator::plan()'s default, a fresh
/// evaluation (trees, lists and all) at every apply().
class Replanning final : public VelocityEvaluator {
 public:
  explicit Replanning(VelocityEvaluator& inner) : inner_(inner) {}
  std::string_view name() const override { return inner_.name(); }
  void induced_velocity(const Segments& s, const Points& t, Points& out) override { inner_.induced_velocity(s, t, out); }

 private:
  VelocityEvaluator& inner_;
};

/// A unit cube sphere in V∞ = (1, 0, 0): its lattice, vortex system, right-hand side and GMRES.
struct SphereSystem {
  static constexpr int kDivisions = 52;
  SegmentKernel kernel{CoreModel::Singular, 2};
  std::vector<Lattice> lattices;
  VortexSystem sys;
  std::vector<int> col;
  Eigen::VectorXd rhs;
  std::unique_ptr<CirculationSolver> solver;
  TreecodeOptions options;
  std::unique_ptr<FmmEvaluator> fmm;

  explicit SphereSystem(double tolerance) {
    options.tolerance = tolerance;
    fmm = std::make_unique<FmmEvaluator>(kernel, options);
    SphereParams p;
    p.mesh = SphereMesh::CubeSphere;
    p.cube_divisions = kDivisions;
    lattices.push_back(build_lattice(make_sphere(p, "sphere", "sphere"), LatticePlacement::MeshCoincident));
    sys = build_vortex_system(lattices, {WakeStrip{}});
    const Lattice& L = lattices.front();
    const int n = L.num_rings();
    col.resize(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) col[static_cast<size_t>(i)] = i;
    rhs.resize(n);
    for (int i = 0; i < n; ++i) rhs(i) = -Vec3(1, 0, 0).dot(Vec3(L.normals.col(i)));
    LinearOptions o;
    o.kind = LinearSolverKind::Gmres;
    o.gmres.matvec = GmresMatvec::Fast;
    o.gmres.tolerance = std::max(1e-8, tolerance);
    solver = std::make_unique<CirculationSolver>(o, std::vector<ClosedBlock>{closed_block(0, n, L.areas)}, L.areas);
  }
  /// One solve from rest with the products of `eval`.
  Eigen::VectorXd solve(VelocityEvaluator& eval) {
    const Lattice& L = lattices.front();
    InfluenceOperator op(eval, sys, col, L.control_points, L.normals, 0.0, 0.0);
    const auto near_field = [&] { return make_near_field(kernel, lattices, sys, L.control_points, L.normals, 0.0, 3.0); };
    Eigen::VectorXd x = Eigen::VectorXd::Zero(rhs.size());
    solver->solve(&op, near_field, rhs, x, 0);
    return x;
  }
};

SphereSystem& sphere(int k) {
  static std::map<int, std::unique_ptr<SphereSystem>> systems;
  auto& s = systems[k];
  if (!s) s = std::make_unique<SphereSystem>(std::pow(10.0, -k));
  return *s;
}

void run(benchmark::State& state, bool plan) {
  SphereSystem& s = sphere(static_cast<int>(state.range(0)));
  Replanning replanning(*s.fmm);
  VelocityEvaluator& eval = plan ? static_cast<VelocityEvaluator&>(*s.fmm) : replanning;
  // The two paths must agree bit for bit: the plan changes where work is done, not the arithmetic.
  const Eigen::VectorXd reference = s.solve(*s.fmm);  // also builds the preconditioner, outside the timing
  Eigen::VectorXd x;
  for (auto _ : state) x = s.solve(eval);
  if (x != reference) {
    std::fprintf(stderr, "plan_reuse: the %s solution differs from the planned one\n", plan ? "plan" : "replan");
    std::exit(1);
  }
  state.counters["panels"] = static_cast<double>(x.size());
  state.counters["products"] = s.solver->summary().last_iterations;
  state.counters["s_per_product"] = benchmark::Counter(
      static_cast<double>(s.solver->summary().last_iterations) * static_cast<double>(state.iterations()),
      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  // One product's plan (trees and lists) and apply phases, from a separate evaluation.
  Points u;
  const Lattice& L = s.lattices.front();
  Segments segs;
  s.sys.fill_segments(reference, {0.0, 0.0}, segs);
  s.fmm->induced_velocity(segs, L.control_points, u);
  const FmmStats& st = s.fmm->last_stats();
  state.counters["plan_s"] = st.build_s + st.lists_s;
  state.counters["apply_s"] = st.total_s() - st.build_s - st.lists_s;
  state.counters["p2m_m2m_s"] = st.p2m_s + st.m2m_s;
  state.counters["m2l_l2l_l2p_s"] = st.m2l_s + st.l2l_s + st.l2p_s;
  state.counters["near_s"] = st.near_s;
}

void BM_GmresFmmSphere_Plan(benchmark::State& state) { run(state, true); }
void BM_GmresFmmSphere_Replan(benchmark::State& state) { run(state, false); }

}  // namespace

BENCHMARK(BM_GmresFmmSphere_Plan)->Arg(6)->Arg(3)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();
BENCHMARK(BM_GmresFmmSphere_Replan)->Arg(6)->Arg(3)->Unit(benchmark::kSecond)->Iterations(1)->UseRealTime();
BENCHMARK_MAIN();
