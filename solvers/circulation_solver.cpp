#include "solvers/circulation_solver.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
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
    if (lu_.factorizations() != checked_factorizations_) check_condition(step);
    x = lu_.solve(rhs);
    transpiration_ = lu_.transpiration();
    summary_.factorizations = lu_.factorizations();
  } else {
    solve_gmres(*product, near_field, rhs, x, step);
  }
  if (!x.allFinite()) throw NumericalFault(step, "bound ring circulations became non-finite");
}

std::string CirculationSolver::name_ring(int g) const {
  return ring_name_ ? ring_name_(g) : "bound ring " + std::to_string(g + 1);
}

void CirculationSolver::check_condition(int step) {
  checked_factorizations_ = lu_.factorizations();
  const double rc = lu_.rcond();
  if (!(min_rcond_ <= rc)) min_rcond_ = rc;
  const bool first = std::isnan(first_rcond_);
  if (first) first_rcond_ = rc;
  char buf[240];
  if (!(rc > 0))
    std::snprintf(buf, sizeof buf, "the influence matrix is singular (its LU has a zero pivot)");
  else if (!(rc > 1e-12))
    std::snprintf(buf, sizeof buf, "the influence matrix is singular to working precision (condition estimate %.3g, above 1e12)", 1 / rc);
  else if (!first && rc < 1e-6 * first_rcond_)
    std::snprintf(buf, sizeof buf,
                  "the influence matrix's condition estimate grew from %.3g at step 0 to %.3g (more than 10^6 times)",
                  1 / first_rcond_, 1 / rc);
  else
    return;
  std::string cause = buf;
  cause += ": its most nearly dependent column is ";
  cause += name_ring(lu_.weakest_column());
  cause += "; coincident, overlapping or colliding surfaces?";
  throw NumericalFault(step, cause);
}

// (A checkpoint written before the watch existed has no state: the restarted run's first
// factorisation is then its baseline.)
void CirculationSolver::set_condition_state(const std::vector<double>& s) {
  if (s.size() != 2) throw std::runtime_error("the checkpoint's condition watch has " + std::to_string(s.size()) + " values, not 2");
  first_rcond_ = s[0];
  min_rcond_ = s[1];
}

std::string bound_ring_name(const std::vector<Surface>& surfaces, const std::vector<int>& offsets, int g) {
  for (size_t s = surfaces.size(); s-- > 0;)
    if (g >= offsets[s]) return panel_name(surfaces[s], g - offsets[s]) + " of surface '" + surfaces[s].name + "'";
  return "bound ring " + std::to_string(g + 1);
}

void CirculationSolver::prepare_near_field(const NearFieldFactory& near_field, int step) {
  if (options_.kind != LinearSolverKind::Gmres || options_.gmres.preconditioner != GmresPreconditioner::NearField ||
      near_field_)
    return;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    near_field_ = near_field();
  } catch (const SingularNearField& e) {
    throw NumericalFault(step, std::string(e.what()) + "; coincident or overlapping surfaces?");
  }
  summary_.near_field_nonzeros = near_field_->nonzeros();
  summary_.setup_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ++summary_.factorizations;
}

void CirculationSolver::solve_gmres(LinearOperator& product, const NearFieldFactory& near_field,
                                    const Eigen::VectorXd& rhs, Eigen::VectorXd& x, int step) {
  const GmresOptions& g = options_.gmres;
  prepare_near_field(near_field, step);
  if (!gmres_) gmres_ = std::make_unique<Gmres>(rhs.size(), g.restart);
  GaugedOperator gauged(product, closed_);
  GaugedPreconditioner pre(near_field_.get(), closed_, areas_);
  const Gmres::Result r = gmres_->solve(gauged, &pre, rhs, x, g.tolerance, g.max_iterations);
  // A stall just above the tolerance is the rounding floor of an ill-conditioned system (a warning,
  // as any missed tolerance); two orders of magnitude above it (or above 0.1 for loose
  // tolerances), the solution is not one.
  if (r.stagnated && r.residual > std::min(100 * g.tolerance, 0.1)) {
    Eigen::Index worst = 0;
    gmres_->residual().cwiseAbs().maxCoeff(&worst);
    char buf[200];
    std::snprintf(buf, sizeof buf, "GMRES stagnated at relative residual %.3g after %d iterations (tolerance %.3g): ",
                  r.residual, r.iterations, g.tolerance);
    std::string cause = buf;
    cause += "a whole restart cycle of ";
    cause += std::to_string(g.restart);
    cause += " made no progress, more than 100 times the tolerance; the largest residual is at ";
    cause += name_ring(static_cast<int>(worst));
    cause += " (raise solver.gmres.restart, or use solver.linear = \"lu\" to see the matrix's condition)";
    throw NumericalFault(step, cause);
  }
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
