#pragma once
// Linear solvers for the bound ring circulations (DESIGN.md step 6, issue 5).
//
// A closed surface's rings are determined only up to a constant (thesis §4.4): the influence
// matrix has the constant vector of each closed surface in its null space. Two paths:
//   lu    — pins one ring per closed surface (its equation is replaced by G_pinned = 0) and
//           factorises the dense matrix with partial pivoting;
//   gmres — restarted GMRES on the unpinned, singular but consistent system, started from the
//           previous solution. The product is the dense matrix or matrix-free through the
//           velocity evaluator; the preconditioner is the sparse near-field part of the matrix
//           (solvers/near_field.hpp). Its output has each closed surface's mean removed, which
//           leaves A·M⁻¹ unchanged (A annihilates constants there) and keeps the null-space
//           component from growing.
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Dense>

#include "core/vortex_system.hpp"
#include "fmm/evaluator.hpp"

namespace fastwake {

enum class LinearSolverKind { Lu, Gmres };
enum class GmresMatvec { Dense, Fast };
enum class GmresPreconditioner { NearField, None };
std::string_view to_string(LinearSolverKind k);
std::string_view to_string(GmresMatvec m);
std::string_view to_string(GmresPreconditioner p);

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
/// by the evaluator. Only segments next to at least one unknown ring are kept.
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
  VelocityEvaluator& eval_;
  std::vector<Item> items_;
  Segments segs_;
  Points cps_, normals_, u_;
};

/// Restarted GMRES with right preconditioning and modified Gram–Schmidt; scratch space is sized
/// once and the iteration allocates nothing (the operator and preconditioner may, inside).
class Gmres {
 public:
  struct Result {
    int iterations = 0;
    double residual = 0;  ///< true relative residual at the end
    bool converged = false;
  };
  Gmres(Eigen::Index n, int restart);
  /// Improves x (the starting guess) towards A x = b. `project` (may be null) is applied to every
  /// preconditioned vector (the closed-surface mean removal).
  Result solve(LinearOperator& A, Preconditioner* M, const Eigen::VectorXd& b, Eigen::VectorXd& x, double tolerance,
               int max_iterations, void (*project)(void*, Eigen::VectorXd&) = nullptr, void* project_data = nullptr);

 private:
  int m_;
  Eigen::MatrixXd V_, H_;
  Eigen::VectorXd cs_, sn_, g_, y_, w_, z_, r_;
};

/// Rings [first, first + count) of one closed surface, in global bound order.
struct ClosedBlock {
  int first = 0;
  int count = 0;
};

/// Subtracts each closed block's mean.
void remove_closed_means(const std::vector<ClosedBlock>& blocks, Eigen::VectorXd& x);

/// Pins one ring per closed block in a copy of A and b: row `first` becomes d·e_first (d: the
/// original diagonal) with right-hand side 0, so G_first = 0.
void pin_closed_rows(const std::vector<ClosedBlock>& blocks, Eigen::MatrixXd& A, Eigen::VectorXd* b);

}  // namespace fastwake
