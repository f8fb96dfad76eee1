#include "solvers/steady.hpp"

#include <chrono>
#include <limits>
#include <stdexcept>

#include "solvers/near_field.hpp"

namespace fastwake {

SteadySolution solve_steady(std::vector<Surface> surfaces, const Vec3& freestream, const SteadyOptions& opt,
                            const ReferenceValues& ref) {
  if (!(opt.wake_length > 0)) throw std::invalid_argument("solve_steady: wake_length must be positive");
  SteadySolution sol;
  sol.surfaces = std::move(surfaces);
  const size_t ns = sol.surfaces.size();
  {
    ScopedTimer t(sol.times, "assemble");
    for (const Surface& s : sol.surfaces) {
      // Closed surfaces have no chordwise structure: rings on the mesh, control points at centroids.
      sol.lattices.push_back(build_lattice(s, s.closed ? LatticePlacement::MeshCoincident : opt.placement));
      sol.wakes.push_back(s.lifting && !s.trailing_edge.empty() ? flat_wake(sol.lattices.back(), freestream, opt.wake_length)
                                                                : WakeStrip{});
    }
    sol.system = build_vortex_system(sol.lattices, sol.wakes);
  }
  const VortexSystem& sys = sol.system;
  const int nb = sys.num_bound_rings;

  // Columns: bound ring g → g; wake ring (0, k) of surface s → the bound ring it leaves from.
  std::vector<int> col(static_cast<size_t>(sys.num_rings), -1);
  for (int g = 0; g < nb; ++g) col[static_cast<size_t>(g)] = g;
  for (size_t s = 0; s < ns; ++s) {
    const WakeStrip& w = sol.wakes[s];
    for (int r = 0; r < w.rows(); ++r)
      for (int k = 0; k + 1 < w.width; ++k)
        col[static_cast<size_t>(sys.wake_offset[s] + w.ring(r, k))] =
            sys.bound_offset[s] + sol.surfaces[s].trailing_edge_panels[static_cast<size_t>(k)];
  }

  Points cps(3, nb), normals(3, nb);
  Eigen::VectorXd areas(nb);
  for (size_t s = 0; s < ns; ++s) {
    cps.middleCols(sys.bound_offset[s], sol.lattices[s].num_rings()) = sol.lattices[s].control_points;
    normals.middleCols(sys.bound_offset[s], sol.lattices[s].num_rings()) = sol.lattices[s].normals;
    areas.segment(sys.bound_offset[s], sol.lattices[s].num_rings()) = sol.lattices[s].areas;
  }
  for (size_t s = 0; s < ns; ++s)
    if (sol.surfaces[s].closed) sol.closed.push_back(closed_block(sys.bound_offset[s], sol.lattices[s].num_rings(), sol.lattices[s].areas));

  auto eval = make_evaluator(opt.evaluator, opt.kernel, &opt.tree);
  const bool gmres = opt.linear.kind == LinearSolverKind::Gmres;
  const bool dense = !gmres || opt.linear.gmres.matvec == GmresMatvec::Dense;
  Eigen::MatrixXd A;
  Eigen::VectorXd rhs(nb);
  {
    ScopedTimer t(sol.times, "assemble");
    if (dense) {
      A = Eigen::MatrixXd::Zero(nb, nb);
      assemble_influence(opt.kernel, sys, col, cps, normals, opt.core_radius, opt.core_radius, A);
    }
    // Fixed surfaces: V_cp = 0, so a·G = −V∞·n.
    for (int i = 0; i < nb; ++i) rhs(i) = -freestream.dot(normals.col(i));
  }
  Eigen::VectorXd Gb;
  if (!gmres) {
    ScopedTimer t(sol.times, "solve");
    PinnedLU lu;
    lu.factorize(std::move(A), sol.closed);
    sol.rcond = lu.rcond();
    Gb = lu.solve(rhs);
    sol.transpiration = lu.transpiration();
    sol.linear.solves = 1;
    sol.linear.factorizations = 1;
  } else {
    ScopedTimer t(sol.times, "solve");
    sol.rcond = std::numeric_limits<double>::quiet_NaN();
    std::unique_ptr<LinearOperator> op;
    if (dense) op = std::make_unique<DenseOperator>(A);
    else op = std::make_unique<InfluenceOperator>(*eval, sys, col, cps, normals, opt.core_radius, opt.core_radius);
    std::unique_ptr<NearFieldPreconditioner> pre;
    if (opt.linear.gmres.preconditioner == GmresPreconditioner::NearField) {
      const auto t0 = std::chrono::steady_clock::now();
      pre = make_near_field(opt.kernel, sol.lattices, sys, cps, normals, opt.core_radius, opt.linear.gmres.near_radius);
      sol.linear.setup_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      sol.linear.factorizations = 1;
      sol.linear.near_field_nonzeros = pre->nonzeros();
    }
    GaugedOperator gauged(*op, sol.closed);
    GaugedPreconditioner gp(pre.get(), sol.closed, areas);
    Gmres solver(nb, opt.linear.gmres.restart);
    Gb = Eigen::VectorXd::Zero(nb);
    const Gmres::Result r = solver.solve(gauged, &gp, rhs, Gb, opt.linear.gmres.tolerance, opt.linear.gmres.max_iterations);
    sol.transpiration.resize(static_cast<Eigen::Index>(sol.closed.size()));
    for (size_t k = 0; k < sol.closed.size(); ++k)
      sol.transpiration(static_cast<Eigen::Index>(k)) = Gb.segment(sol.closed[k].first, sol.closed[k].count).mean();
    sol.linear.solves = 1;
    sol.linear.last_iterations = sol.linear.total_iterations = sol.linear.max_iterations_used = r.iterations;
    sol.linear.last_residual = sol.linear.max_residual = r.residual;
    sol.linear.converged = r.converged;
  }
  sol.G.resize(sys.num_rings);
  for (int r = 0; r < sys.num_rings; ++r) sol.G(r) = Gb(col[static_cast<size_t>(r)]);
  {
    ScopedTimer t(sol.times, "loads");
    Segments segs;
    sys.fill_segments(sol.G, {opt.core_radius, opt.core_radius}, segs);
    Points induced;
    eval->induced_velocity(segs, cps, induced);
    sol.mean_velocity = induced.colwise() + freestream;
    // Fixed surfaces: V_m − V_cp = V_m.
    sol.panel_loads = pressure_jump_loads(sys, sol.G, normals, areas, cps, sol.mean_velocity, Eigen::VectorXd(), ref);
    sol.closed_flow.resize(ns);
    const double q = ref.dynamic_pressure();
    for (size_t s = 0; s < ns; ++s) {
      if (!sol.surfaces[s].closed) continue;
      const int o = sys.bound_offset[s], n = sol.lattices[s].num_rings();
      sol.closed_flow[s] = closed_surface_flow(sol.lattices[s], sol.G.segment(o, n), sol.mean_velocity.middleCols(o, n),
                                               freestream.replicate(1, n), ref.velocity);
      for (int k = 0; k < n; ++k) {
        const int i = o + k;
        const Vec3 f = -q * sol.closed_flow[s].cp(k) * areas(i) * Vec3(normals.col(i));
        sol.panel_loads.force.col(i) = f;
        sol.panel_loads.moment.col(i) = Vec3(cps.col(i)).cross(f);
        sol.panel_loads.dcp(i) = sol.closed_flow[s].cp(k);
      }
    }
    for (size_t s = 0; s < ns; ++s) {
      sol.surface_loads.push_back(
          integrate_loads(sol.panel_loads, sys.bound_offset[s], sol.lattices[s].num_rings(), ref.point));
      sol.total += sol.surface_loads.back();
    }
  }
  return sol;
}

}  // namespace fastwake
