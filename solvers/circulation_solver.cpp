#include "solvers/circulation_solver.hpp"

#include <chrono>
#include <limits>
#include <string>

#include "solvers/faults.hpp"

namespace fastwake {

CirculationSolver::CirculationSolver(const LinearOptions& options, std::vector<ClosedBlock> closed,
                                     Eigen::VectorXd areas)
    : options_(options), closed_(std::move(closed)), areas_(std::move(areas)) {}

void CirculationSolver::factorize(const Eigen::MatrixXd& A) { lu_.factorize(A, closed_); }
void CirculationSolver::factorize(Eigen::MatrixXd&& A) { lu_.factorize(std::move(A), closed_); }

bool CirculationSolver::factorized() const {
  return options_.kind == LinearSolverKind::Gmres || lu_.factorized();
}

void CirculationSolver::invalidate() {
  lu_.invalidate();
  near_field_.reset();
}

double CirculationSolver::rcond() const {
  return options_.kind == LinearSolverKind::Lu ? lu_.rcond() : std::numeric_limits<double>::quiet_NaN();
}

void CirculationSolver::solve(LinearOperator* product, const NearFieldFactory& near_field, const Eigen::VectorXd& rhs,
                              Eigen::VectorXd& x, int step) {
  ++summary_.solves;
  if (options_.kind == LinearSolverKind::Lu) {
    if (!(lu_.rcond() > 1e-12))
      throw NumericalFault(step, "the influence matrix is singular to working precision (rcond estimate " +
                                     std::to_string(lu_.rcond()) + "): coincident or overlapping surfaces?");
    x = lu_.solve(rhs);
    transpiration_ = lu_.transpiration();
    summary_.factorizations = lu_.factorizations();
  } else {
    solve_gmres(*product, near_field, rhs, x);
  }
  if (!x.allFinite()) throw NumericalFault(step, "bound ring circulations became non-finite");
}

void CirculationSolver::prepare_near_field(const NearFieldFactory& near_field) {
  if (options_.kind != LinearSolverKind::Gmres || options_.gmres.preconditioner != GmresPreconditioner::NearField ||
      near_field_)
    return;
  const auto t0 = std::chrono::steady_clock::now();
  near_field_ = near_field();
  summary_.near_field_nonzeros = near_field_->nonzeros();
  summary_.setup_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ++summary_.factorizations;
}

void CirculationSolver::solve_gmres(LinearOperator& product, const NearFieldFactory& near_field,
                                    const Eigen::VectorXd& rhs, Eigen::VectorXd& x) {
  const GmresOptions& g = options_.gmres;
  prepare_near_field(near_field);
  if (!gmres_) gmres_ = std::make_unique<Gmres>(rhs.size(), g.restart);
  GaugedOperator gauged(product, closed_);
  GaugedPreconditioner pre(near_field_.get(), closed_, areas_);
  const Gmres::Result r = gmres_->solve(gauged, &pre, rhs, x, g.tolerance, g.max_iterations);
  summary_.last_iterations = r.iterations;
  summary_.total_iterations += r.iterations;
  summary_.max_iterations_used = std::max(summary_.max_iterations_used, r.iterations);
  summary_.last_residual = r.residual;
  summary_.max_residual = std::max(summary_.max_residual, r.residual);
  summary_.converged = summary_.converged && r.converged;
  transpiration_.resize(static_cast<Eigen::Index>(closed_.size()));
  for (size_t k = 0; k < closed_.size(); ++k)
    transpiration_(static_cast<Eigen::Index>(k)) = x.segment(closed_[k].first, closed_[k].count).mean();
}

std::vector<ClosedSurfaceFlow> closed_surface_loads(const std::vector<Surface>& surfaces,
                                                    const std::vector<Lattice>& lattices,
                                                    const std::vector<int>& bound_offset, const Eigen::VectorXd& G,
                                                    const Points& relative, const Points& onset,
                                                    const ReferenceValues& ref, PanelLoads& loads) {
  std::vector<ClosedSurfaceFlow> flows(surfaces.size());
  const double q = ref.dynamic_pressure();
  for (size_t s = 0; s < surfaces.size(); ++s) {
    if (!surfaces[s].closed) continue;
    const Lattice& L = lattices[s];
    const int o = bound_offset[s], n = L.num_rings();
    flows[s] = closed_surface_flow(L, G.segment(o, n), relative.middleCols(o, n), onset.middleCols(o, n), ref.velocity);
    for (int k = 0; k < n; ++k) {
      const int i = o + k;
      const Vec3 force = -q * flows[s].cp(k) * L.areas(k) * Vec3(L.normals.col(k));
      loads.force.col(i) = force;
      loads.moment.col(i) = Vec3(L.control_points.col(k)).cross(force);
      loads.dcp(i) = flows[s].cp(k);
    }
  }
  return flows;
}

}  // namespace fastwake
