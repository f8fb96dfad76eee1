#include "solvers/steady.hpp"

#include <stdexcept>

#include "solvers/circulation_solver.hpp"

namespace fastwake {

namespace {

void build_lattices(SteadySolution& sol, const Vec3& freestream, const SteadyOptions& opt) {
  for (const Surface& s : sol.surfaces) {
    // Closed surfaces have no chordwise structure: rings on the mesh, control points at centroids.
    sol.lattices.push_back(build_lattice(s, s.closed ? LatticePlacement::MeshCoincident : opt.placement));
    sol.wakes.push_back(s.lifting && !s.trailing_edge.empty() ? flat_wake(sol.lattices.back(), freestream, opt.wake_length)
                                                              : WakeStrip{});
  }
  sol.system = build_vortex_system(sol.lattices, sol.wakes);
  sol.system.images = opt.images;
}

/// Columns: bound ring g → g; wake ring (0, k) of surface s → the bound ring it leaves from.
std::vector<int> wake_columns(const SteadySolution& sol) {
  const VortexSystem& sys = sol.system;
  std::vector<int> col(static_cast<size_t>(sys.num_rings), -1);
  for (int g = 0; g < sys.num_bound_rings; ++g) col[static_cast<size_t>(g)] = g;
  for (size_t s = 0; s < sol.surfaces.size(); ++s) {
    const WakeStrip& w = sol.wakes[s];
    for (int r = 0; r < w.rows(); ++r)
      for (int k = 0; k + 1 < w.width; ++k)
        col[static_cast<size_t>(sys.wake_offset[s] + w.ring(r, k))] =
            sys.bound_offset[s] + sol.surfaces[s].trailing_edge_panels[static_cast<size_t>(k)];
  }
  return col;
}

/// Control points, normals and areas in global bound order; the closed surfaces' blocks.
void gather_control_points(SteadySolution& sol, Points& cps, Points& normals, Eigen::VectorXd& areas) {
  const VortexSystem& sys = sol.system;
  for (size_t s = 0; s < sol.surfaces.size(); ++s) {
    const Lattice& L = sol.lattices[s];
    cps.middleCols(sys.bound_offset[s], L.num_rings()) = L.control_points;
    normals.middleCols(sys.bound_offset[s], L.num_rings()) = L.normals;
    areas.segment(sys.bound_offset[s], L.num_rings()) = L.areas;
    if (sol.surfaces[s].closed) sol.closed.push_back(closed_block(sys.bound_offset[s], L.num_rings(), L.areas));
  }
}

}  // namespace

SteadySolution solve_steady(std::vector<Surface> surfaces, const Vec3& freestream, const SteadyOptions& opt,
                            const ReferenceValues& ref) {
  if (!(opt.wake_length > 0)) throw std::invalid_argument("solve_steady: wake_length must be positive");
  SteadySolution sol;
  sol.surfaces = std::move(surfaces);
  {
    ScopedTimer t(sol.times, "assemble");
    build_lattices(sol, freestream, opt);
  }
  const VortexSystem& sys = sol.system;
  const int nb = sys.num_bound_rings;
  const std::vector<int> col = wake_columns(sol);
  Points cps(3, nb), normals(3, nb);
  Eigen::VectorXd areas(nb);
  gather_control_points(sol, cps, normals, areas);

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
  Eigen::VectorXd Gb = Eigen::VectorXd::Zero(nb);
  {
    ScopedTimer t(sol.times, "solve");
    CirculationSolver solver(opt.linear, sol.closed, areas);
    solver.set_ring_names([&](int g) { return bound_ring_name(sol.surfaces, sys.bound_offset, g); });
    std::unique_ptr<LinearOperator> op;
    if (!gmres) solver.factorize(std::move(A));
    else if (dense) op = std::make_unique<DenseOperator>(A);
    else op = std::make_unique<InfluenceOperator>(*eval, sys, col, cps, normals, opt.core_radius, opt.core_radius);
    const auto near_field = [&] {
      return make_near_field(opt.kernel, sol.lattices, sys, cps, normals, opt.core_radius, opt.linear.gmres.near_radius);
    };
    sol.viscous = ViscousCorrection(sol.surfaces, sol.lattices, sys.bound_offset, opt.viscous);
    const Points onset = freestream.replicate(1, nb);
    solve_with_correction(
        sol.viscous, rhs, onset, sol.viscous.tangents(), normals,
        [&](const Eigen::VectorXd& b) { solver.solve(op.get(), near_field, b, Gb, 0); }, [&]() -> const Eigen::VectorXd& { return Gb; });
    sol.rcond = solver.rcond();
    sol.transpiration = solver.transpiration();
    sol.linear = solver.summary();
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
    if (opt.force == ForceMethod::KuttaJoukowski) {
      const std::vector<int> edges = force_edges(sys, lifting_rings(sol.surfaces, sol.lattices));
      const Points mid = edge_midpoints(sys, edges);
      Points v_edge;
      eval->induced_velocity(segs, mid, v_edge);
      v_edge.colwise() += freestream;
      sol.panel_loads = kutta_joukowski_loads(sys, sol.G, edges, v_edge, normals, areas, cps, Eigen::VectorXd(), ref);
    } else {
      sol.panel_loads = pressure_jump_loads(sys, sol.G, normals, areas, cps, sol.mean_velocity, Eigen::VectorXd(), ref);
    }
    sol.closed_flow = closed_surface_loads(sol.surfaces, sol.lattices, sys.bound_offset, sol.G, sol.mean_velocity,
                                           freestream.replicate(1, nb), ref, sol.panel_loads);
    for (size_t s = 0; s < sol.surfaces.size(); ++s) {
      sol.surface_loads.push_back(
          integrate_loads(sol.panel_loads, sys.bound_offset[s], sol.lattices[s].num_rings(), ref.point));
      sol.total += sol.surface_loads.back();
    }
  }
  return sol;
}

}  // namespace fastwake
