#pragma once
// The solve for the bound ring circulations, shared by the steady and the unsteady solver: the
// pinned dense LU, or restarted GMRES on the gauged system of closed surfaces (solvers/linear.hpp)
// with a dense or matrix-free product and the near-field preconditioner (solvers/near_field.hpp).
// And the loads of closed surfaces, which both solvers take from the surface velocity.
#include <functional>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "core/closed_body.hpp"
#include "core/loads.hpp"
#include "core/surface.hpp"
#include "solvers/linear.hpp"
#include "solvers/near_field.hpp"

namespace fastwake {

class CirculationSolver {
 public:
  /// Builds the near-field preconditioner of the current geometry (called when GMRES needs one).
  using NearFieldFactory = std::function<std::unique_ptr<NearFieldPreconditioner>()>;

  /// closed: the closed surfaces' ring blocks; areas: every bound ring's area (global bound order).
  CirculationSolver(const LinearOptions& options, std::vector<ClosedBlock> closed, Eigen::VectorXd areas);

  /// lu: factorises a copy of A (or takes A over) with the closed blocks pinned.
  void factorize(const Eigen::MatrixXd& A);
  void factorize(Eigen::MatrixXd&& A);
  /// lu: the factors are current. gmres: always true.
  bool factorized() const;
  /// The matrix and the near field changed (bodies in relative motion): the LU must be factorised
  /// again and the preconditioner rebuilt before the next solve.
  void invalidate();

  /// Solves for x (gmres: x is the starting guess). `product` is GMRES's A (dense or matrix-free;
  /// unused by lu). Throws NumericalFault(step), naming the ring where it is, when
  ///   - the LU's condition estimate is above 1e12 (singular to working precision), or grew by
  ///     more than 1e6 since the first factorisation (bodies in relative motion only);
  ///   - GMRES stagnates (a whole restart cycle without progress) more than 100 times above its
  ///     tolerance (closer, it is a missed tolerance: counted in the summary, not a fault);
  ///   - the solution is not finite.
  void solve(LinearOperator* product, const NearFieldFactory& near_field, const Eigen::VectorXd& rhs,
             Eigen::VectorXd& x, int step);

  /// gmres with the near-field preconditioner: builds it now from `near_field` if there is none
  /// (a restarted run builds it where the uninterrupted run did, at step 0). Otherwise nothing.
  /// Throws NumericalFault(step) when the near field is singular.
  void prepare_near_field(const NearFieldFactory& near_field, int step);

  /// Names global bound ring g in fault messages ("panel 3 (chordwise 1, spanwise 3) of surface
  /// 'wing'", see bound_ring_name); without it, "bound ring g".
  void set_ring_names(std::function<std::string(int)> name) { ring_name_ = std::move(name); }

  /// Reciprocal condition estimate of the last LU (NaN for gmres).
  double rcond() const;
  /// The smallest of every LU's reciprocal condition estimate so far (NaN for gmres).
  double min_rcond() const { return min_rcond_; }
  /// The condition watch's memory (the first and the smallest rcond), for checkpoints: a restarted
  /// run compares with the uninterrupted run's first factorisation.
  std::vector<double> condition_state() const { return {first_rcond_, min_rcond_}; }
  void set_condition_state(const std::vector<double>& s);
  /// Per closed block: the uniform transpiration velocity of the last solve (PinnedLU).
  const Eigen::VectorXd& transpiration() const { return transpiration_; }
  const LinearSummary& summary() const { return summary_; }
  const LinearOptions& options() const { return options_; }
  const std::vector<ClosedBlock>& closed() const { return closed_; }

 private:
  std::string name_ring(int g) const;
  /// After a new LU factorisation: the condition watch (see solve).
  void check_condition(int step);
  void solve_gmres(LinearOperator& product, const NearFieldFactory& near_field, const Eigen::VectorXd& rhs,
                   Eigen::VectorXd& x, int step);

  LinearOptions options_;
  std::vector<ClosedBlock> closed_;
  Eigen::VectorXd areas_;
  PinnedLU lu_;
  std::unique_ptr<Gmres> gmres_;
  std::unique_ptr<NearFieldPreconditioner> near_field_;
  Eigen::VectorXd transpiration_;
  LinearSummary summary_;
  std::function<std::string(int)> ring_name_;
  double first_rcond_ = std::numeric_limits<double>::quiet_NaN();
  double min_rcond_ = std::numeric_limits<double>::quiet_NaN();
  int checked_factorizations_ = 0;  ///< the LU factorisations whose condition has been checked
};

/// "panel p (chordwise i, spanwise j) of surface 'name'" for global bound ring g, the surfaces'
/// rings starting at offsets[s].
std::string bound_ring_name(const std::vector<Surface>& surfaces, const std::vector<int>& offsets, int g);

/// Closed surfaces' panel loads from the steady Bernoulli equation with the exterior surface
/// velocity (∂Φ/∂t left out, see core/closed_body.cpp): force −q·Cp·A·n at the control point,
/// dcp = Cp. `relative` is V − V_cp and `onset` V∞ − V_cp at every control point (global bound
/// order); overwrites the closed surfaces' entries of `loads` and returns each surface's flow
/// (empty for lifting surfaces).
std::vector<ClosedSurfaceFlow> closed_surface_loads(const std::vector<Surface>& surfaces,
                                                    const std::vector<Lattice>& lattices,
                                                    const std::vector<int>& bound_offset, const Eigen::VectorXd& G,
                                                    const Points& relative, const Points& onset,
                                                    const ReferenceValues& ref, PanelLoads& loads);

}  // namespace fastwake
