#pragma once
// Linear solvers for the bound ring circulations (docs/theory.md, "Closed bodies").
//
// A closed surface's rings are determined only up to a constant (thesis §4.4): the influence
// matrix has the constant vector of each closed surface in its null space. Two paths:
//   lu    — pins one ring per closed surface (its equation is replaced by G_pinned = 0) and
//           factorises the dense matrix with partial pivoting;
//   gmres — restarted GMRES on the unpinned system (with the rank-one gauge term of
//           GaugedOperator on closed surfaces), started from the previous solution. The product
//           is the dense matrix or matrix-free through the velocity evaluator; the
//           preconditioner is the sparse near-field part of the matrix (solvers/near_field.hpp).
// Both solve the same equations (PinnedLU explains the uniform transpiration that makes the
// singular system consistent), so they agree up to a constant per closed surface.
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Dense>

#include "core/options.hpp"
#include "core/vortex_system.hpp"
#include "fmm/evaluator.hpp"

namespace fastwake {


struct GmresOptions {
  double tolerance = 1e-8;    ///< stop when |b − A x| ≤ tolerance · |b|
  int restart = 60;           ///< Krylov vectors per cycle
  int max_iterations = 1000;  ///< matrix–vector products in all (per solve)
  GmresMatvec matvec = GmresMatvec::Dense;
  GmresPreconditioner preconditioner = GmresPreconditioner::NearField;
  double near_radius = 3.0;   ///< near-field radius in mean panel sizes √(area / panels)
  std::string validate() const;  ///< empty when valid
};

struct LinearOptions {
  LinearSolverKind kind = LinearSolverKind::Lu;
  GmresOptions gmres;
};

/// How the solves went (summary.json "solver").
struct LinearSummary {
  int solves = 0;
  int factorizations = 0;       ///< dense LU (lu) or sparse near-field factorisations (gmres)
  int last_iterations = 0;      ///< gmres: matrix–vector products of the last solve
  int total_iterations = 0;
  int max_iterations_used = 0;  ///< the most products any one solve took
  double last_residual = 0;     ///< gmres: |b − A x| / |b| of the last solve (true residual)
  double max_residual = 0;
  bool converged = true;        ///< every solve reached the tolerance
  int near_field_nonzeros = 0;  ///< entries of the near-field preconditioner
  double setup_seconds = 0;     ///< building and factorising the preconditioner
};

/// y = A x for vectors of size().
class LinearOperator {
 public:
  virtual ~LinearOperator() = default;
  virtual Eigen::Index size() const = 0;
  virtual void apply(const Eigen::VectorXd& x, Eigen::VectorXd& y) = 0;
};

/// z ≈ M⁻¹ r.
class Preconditioner {
 public:
  virtual ~Preconditioner() = default;
  virtual void apply(const Eigen::VectorXd& r, Eigen::VectorXd& z) = 0;
};

class DenseOperator final : public LinearOperator {
 public:
  explicit DenseOperator(const Eigen::MatrixXd& A) : A_(A) {}
  Eigen::Index size() const override { return A_.rows(); }
  void apply(const Eigen::VectorXd& x, Eigen::VectorXd& y) override { y.noalias() = A_ * x; }

 private:
  const Eigen::MatrixXd& A_;
};

/// Matrix-free influence: (A x)_i = n_i · u(x_i), the velocity at control point i of every
/// segment with the ring circulations G_r = x[column(r)] (0 for rings without a column), summed
/// by the evaluator. Only segments next to at least one unknown ring are kept. The geometry does
/// not change between products, so the evaluator plans once (EvaluationPlan) and every product
/// only applies the plan.
class InfluenceOperator final : public LinearOperator {
 public:
  InfluenceOperator(VelocityEvaluator& evaluator, const VortexSystem& sys, std::vector<int> ring_to_column,
                    const Points& control_points, const Points& normals, double rc_bound, double rc_wake);
  Eigen::Index size() const override { return cps_.cols(); }
  void apply(const Eigen::VectorXd& x, Eigen::VectorXd& y) override;

 private:
  struct Item {
    int plus, minus;  ///< columns, −1 for none
  };
  std::vector<Item> items_;
  size_t per_ = 1;  ///< segments per item: 2 with an image plane (the segment, then its image)
  Segments segs_;
  Points cps_, normals_, u_;
  std::unique_ptr<EvaluationPlan> plan_;
};

/// Restarted GMRES with right preconditioning and modified Gram–Schmidt; scratch space is sized
/// once and the iteration allocates nothing (the operator and preconditioner may, inside).
class Gmres {
 public:
  struct Result {
    int iterations = 0;
    double residual = 0;  ///< true relative residual at the end
    bool converged = false;
    /// A whole restart cycle left the residual where it was (above the tolerance): more
    /// iterations would not help. Reaching max_iterations while still progressing is not this.
    bool stagnated = false;
  };
  Gmres(Eigen::Index n, int restart);
  /// Improves x (the starting guess) towards A x = b; M may be null (no preconditioner).
  Result solve(LinearOperator& A, Preconditioner* M, const Eigen::VectorXd& b, Eigen::VectorXd& x, double tolerance,
               int max_iterations);
  /// b − A x at the end of the last solve.
  const Eigen::VectorXd& residual() const { return r_; }

 private:
  int m_;
  Eigen::MatrixXd V_, H_;
  Eigen::VectorXd cs_, sn_, g_, y_, w_, z_, r_;
};

/// Rings [first, first + count) of one closed surface, in global bound order; `pinned` is the
/// ring the LU pins (the largest panel: the dropped equation is the best-resolved flux).
struct ClosedBlock {
  int first = 0;
  int count = 0;
  int pinned = 0;
};

/// The block of rings [first, first + count); `areas` (count entries: the block's ring areas)
/// picks the pinned ring, the largest.
ClosedBlock closed_block(int first, int count, const Eigen::VectorXd& areas);

/// Why the closed-body system needs more than a pin: A·1_b = 0 for the constant on every closed
/// surface b, so A has a left null vector w_b too, but the discrete right-hand side is not exactly
/// orthogonal to it (the midpoint-rule flux of a ring's velocity through the closed mesh is not
/// exactly zero): the singular system has, strictly, no solution. A pinned row then takes the
/// whole mismatch as a spurious source at that one panel (measured on a fuselage with tiny tip
/// panels: Cp of −6500 there, and a drag of 4.5 q S). Both paths therefore solve
///   A G = b − Σ_b s_b 1_b,
/// the mismatch absorbed as a uniform transpiration velocity s_b over each closed surface (zero
/// when the problem is symmetric, as the sphere is, and O(h²) in general): the LU pins one ring per
/// closed surface after making b consistent with the w_b (from one transposed solve each with the
/// same factors); GMRES solves the nonsingular A G + Σ_b 1_b mean_b(G) = b (GaugedOperator),
/// which has the same solution up to the constants. `transpiration()` reports the s_b.
class PinnedLU {
 public:
  /// Copies A (or takes it over with the rvalue overload: no second dense matrix), pins the
  /// blocks' rings and factorises; computes the left null vectors.
  void factorize(const Eigen::MatrixXd& A, const std::vector<ClosedBlock>& blocks);
  void factorize(Eigen::MatrixXd&& A, const std::vector<ClosedBlock>& blocks);
  bool factorized() const { return lu_.has_value(); }
  void invalidate() { lu_.reset(); }
  Eigen::VectorXd solve(const Eigen::VectorXd& b);
  double rcond() const { return lu_ ? lu_->rcond() : 0.0; }
  /// The column k whose pivot |U(k,k)| is the smallest (the first zero one): the ring whose
  /// influence is the most nearly a combination of the earlier columns' (where a singular matrix is
  /// singular).
  int weakest_column() const;
  int factorizations() const { return count_; }
  /// s_b of the last solve, one per closed block.
  const Eigen::VectorXd& transpiration() const { return s_; }

 private:
  void finish(const std::vector<ClosedBlock>& blocks);
  Eigen::MatrixXd m_;  ///< the pinned matrix, factorised in place
  std::optional<Eigen::PartialPivLU<Eigen::Ref<Eigen::MatrixXd>>> lu_;
  std::vector<ClosedBlock> blocks_;
  std::vector<Eigen::VectorXd> w_;  ///< left null vectors, one per block
  Eigen::MatrixXd W_;               ///< W(b, c) = w_b · 1_c
  Eigen::VectorXd s_;
  int count_ = 0;
};

/// A G + Σ_b 1_b mean_b(G): nonsingular, see PinnedLU.
class GaugedOperator final : public LinearOperator {
 public:
  GaugedOperator(LinearOperator& A, std::vector<ClosedBlock> blocks) : A_(A), blocks_(std::move(blocks)) {}
  Eigen::Index size() const override { return A_.size(); }
  void apply(const Eigen::VectorXd& x, Eigen::VectorXd& y) override {
    A_.apply(x, y);
    for (const ClosedBlock& c : blocks_) y.segment(c.first, c.count).array() += x.segment(c.first, c.count).mean();
  }

 private:
  LinearOperator& A_;
  std::vector<ClosedBlock> blocks_;
};

/// The preconditioner of the gauged system: the part of r along 1_b (measured with the panel
/// areas, the approximate left null vector) goes to the constant mode, whose image under the
/// gauged operator is exactly 1_b; the rest through `inner` (or the identity) with each block's
/// mean removed, which A annihilates anyway and which keeps a near-singular near field from
/// inflating the constants.
class GaugedPreconditioner final : public Preconditioner {
 public:
  GaugedPreconditioner(Preconditioner* inner, std::vector<ClosedBlock> blocks, const Eigen::VectorXd& areas)
      : inner_(inner), blocks_(std::move(blocks)), areas_(areas), t_(areas.size()) {}
  void apply(const Eigen::VectorXd& r, Eigen::VectorXd& z) override;

 private:
  Preconditioner* inner_;
  std::vector<ClosedBlock> blocks_;
  Eigen::VectorXd areas_, t_;
  std::vector<double> c_;
};

}  // namespace fastwake
