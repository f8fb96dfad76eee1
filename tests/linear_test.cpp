// The linear solvers of solvers/linear.hpp on small matrices with known answers: restarted GMRES
// against LU, and the closed-surface treatment of a singular, slightly inconsistent system.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <random>
#include <string>

#include "solvers/circulation_solver.hpp"
#include "solvers/faults.hpp"
#include "solvers/linear.hpp"

// Counts heap allocations while `counting` is set: malloc itself is interposed (glibc), since
// Eigen allocates with std::malloc, not operator new.
namespace {
std::atomic<bool> counting{false};
std::atomic<long> allocations{0};
}  // namespace

// Not under the sanitizers (make sanitize), which own malloc themselves.
#ifndef FASTWAKE_SANITIZE
extern "C" void* __libc_malloc(std::size_t);
extern "C" void* malloc(std::size_t n) {
  if (counting) ++allocations;
  return __libc_malloc(n);
}
#endif

namespace fastwake {
namespace {

Eigen::MatrixXd random_matrix(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g;
  Eigen::MatrixXd A(n, n);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) A(i, j) = g(rng) / std::sqrt(n);
  A.diagonal().array() += 2.0;  // nonsymmetric, eigenvalues around 2
  return A;
}

class Jacobi final : public Preconditioner {
 public:
  explicit Jacobi(const Eigen::MatrixXd& A) : d_(A.diagonal()) {}
  void apply(const Eigen::VectorXd& r, Eigen::VectorXd& z) override { z = r.cwiseQuotient(d_); }

 private:
  Eigen::VectorXd d_;
};

TEST(Gmres, MatchesLuWithAndWithoutRestartsAndPreconditioner) {
  const int n = 150;
  const Eigen::MatrixXd A = random_matrix(n, 7);
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(n, -1.0, 2.0);
  const Eigen::VectorXd exact = A.partialPivLu().solve(b);
  DenseOperator op(A);
  Jacobi jac(A);
  for (int restart : {5, 30, 150})
    for (Preconditioner* M : {static_cast<Preconditioner*>(nullptr), static_cast<Preconditioner*>(&jac)}) {
      Gmres g(n, restart);
      Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
      const Gmres::Result r = g.solve(op, M, b, x, 1e-12, 2000);
      EXPECT_TRUE(r.converged) << "restart " << restart << ": residual " << r.residual;
      EXPECT_LE(r.residual, 1e-12);
      EXPECT_LT((x - exact).norm() / exact.norm(), 1e-10) << "restart " << restart;
      // Started from the answer, no product is needed.
      Eigen::VectorXd y = exact;
      EXPECT_EQ(g.solve(op, M, b, y, 1e-10, 2000).iterations, 0);
    }
  // Too few products: reported as not converged, with the true residual.
  Gmres g(n, 5);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
  const Gmres::Result r = g.solve(op, nullptr, b, x, 1e-14, 3);
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.iterations, 3);
  EXPECT_NEAR(r.residual, (b - A * x).norm() / b.norm(), 1e-12);
}

// The iteration takes its scratch space from the Gmres object: with a dense product and no
// preconditioner (neither allocates) a whole solve, restarts included, allocates nothing.
TEST(Gmres, SolveAllocatesNothing) {
#ifdef FASTWAKE_SANITIZE
  GTEST_SKIP() << "malloc is the sanitizers' in this build: allocations are counted in the Release build";
#endif
  const int n = 120;
  const Eigen::MatrixXd A = random_matrix(n, 3);
  const Eigen::VectorXd b = Eigen::VectorXd::Ones(n);
  DenseOperator op(A);
  Gmres g(n, 8);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
  allocations = 0;
  counting = true;
  const Gmres::Result r = g.solve(op, nullptr, b, x, 1e-12, 500);
  counting = false;
  EXPECT_TRUE(r.converged);
  EXPECT_GT(r.iterations, 8) << "the solve should have restarted";
  EXPECT_EQ(allocations.load(), 0) << "heap allocations inside Gmres::solve";
}

// A "closed block" system: rows/columns 0…k−1 form a block whose columns sum to zero (A·1_b = 0),
// the rest is regular. The right-hand side is made slightly inconsistent with the left null
// vector. The pinned LU and the gauged GMRES must both return A G = b − s·1_b with the same s,
// and G equal up to a constant on the block.
TEST(ClosedSystem, PinnedLuAndGaugedGmresSolveTheSameConsistentSystem) {
  const int n = 60, k = 40;
  Eigen::MatrixXd A = random_matrix(n, 11);
  for (int i = 0; i < n; ++i) A(i, k - 1) = -A.row(i).head(k - 1).sum();  // block columns sum to 0
  ASSERT_LT((A.leftCols(k).rowwise().sum()).norm(), 1e-12);
  const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(n, 0.5, -1.0);
  const std::vector<ClosedBlock> blocks{closed_block(0, k, Eigen::VectorXd::LinSpaced(k, 1.0, 2.0))};
  EXPECT_EQ(blocks[0].pinned, k - 1) << "the largest 'area' is pinned";

  PinnedLU lu;
  lu.factorize(A, blocks);
  const Eigen::VectorXd G = lu.solve(b);
  const double s = lu.transpiration()(0);
  Eigen::VectorXd b_consistent = b;
  b_consistent.head(k).array() -= s;
  EXPECT_LT((A * G - b_consistent).norm(), 1e-10 * b.norm()) << "every equation holds, the pinned one too";
  EXPECT_EQ(G(blocks[0].pinned), 0.0);
  EXPECT_GT(std::abs(s), 1e-3) << "a random right-hand side is not consistent";

  DenseOperator op(A);
  GaugedOperator gauged(op, blocks);
  const Eigen::VectorXd areas = Eigen::VectorXd::Constant(n, 1.0);
  GaugedPreconditioner none(nullptr, blocks, areas);
  Gmres g(n, 20);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
  const Gmres::Result r = g.solve(gauged, &none, b, x, 1e-13, 2000);
  EXPECT_TRUE(r.converged) << r.residual;
  EXPECT_NEAR(x.head(k).mean(), s, 1e-10) << "the gauge term's constant is the transpiration";
  Eigen::VectorXd d = x - G;
  EXPECT_LT((d.head(k).array() - d.head(k).mean()).abs().maxCoeff(), 1e-9) << "block: equal up to a constant";
  EXPECT_LT(d.tail(n - k).cwiseAbs().maxCoeff(), 1e-9) << "outside the block: equal";
}

}  // namespace
}  // namespace fastwake

namespace fastwake {
namespace {

// The cyclic shift S e_i = e_{i+1 mod n} with b = e_1: the Krylov space of m < n products holds
// no better x than 0 (the answer is e_n), so restarted GMRES(m) makes no progress at all, the
// textbook stagnating system. It must say so, and not only that it missed the tolerance.
Eigen::MatrixXd cyclic_shift(int n) {
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i < n; ++i) S((i + 1) % n, i) = 1.0;
  return S;
}

TEST(Gmres, ACyclicShiftStagnatesAndSaysSo) {
  const int n = 10;
  const Eigen::MatrixXd S = cyclic_shift(n);
  DenseOperator op(S);  // holds a reference
  const Eigen::VectorXd b = Eigen::VectorXd::Unit(n, 0);
  Gmres g(n, 3);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
  const Gmres::Result r = g.solve(op, nullptr, b, x, 1e-8, 1000);
  EXPECT_TRUE(r.stagnated);
  EXPECT_FALSE(r.converged);
  EXPECT_EQ(r.iterations, 3) << "one cycle without progress ends the solve";
  EXPECT_NEAR(r.residual, 1.0, 1e-12);
  // With a whole Krylov space GMRES solves it: no stagnation.
  Gmres full(n, n);
  x.setZero();
  const Gmres::Result ok = full.solve(op, nullptr, b, x, 1e-8, 1000);
  EXPECT_TRUE(ok.converged);
  EXPECT_FALSE(ok.stagnated);
  // Running out of products while still progressing is not stagnation.
  const Eigen::MatrixXd A = random_matrix(60, 5);
  DenseOperator op2(A);
  Gmres short_run(60, 5);
  Eigen::VectorXd y = Eigen::VectorXd::Zero(60);
  const Gmres::Result cut = short_run.solve(op2, nullptr, Eigen::VectorXd::Ones(60), y, 1e-14, 7);
  EXPECT_FALSE(cut.converged);
  EXPECT_FALSE(cut.stagnated);
}

// In the circulation solve a stagnating GMRES is a numerical fault (exit code 3) naming the step,
// the residual and the ring with the largest residual; a singular LU names its most nearly
// dependent column.
TEST(CirculationSolver, StagnationAndSingularityAreFaultsNamingTheRing) {
  const int n = 10;
  LinearOptions gm;
  gm.kind = LinearSolverKind::Gmres;
  gm.gmres.preconditioner = GmresPreconditioner::None;
  gm.gmres.restart = 3;
  CirculationSolver solver(gm, {}, Eigen::VectorXd::Ones(n));
  solver.set_ring_names([](int g) { return "ring #" + std::to_string(g); });
  const Eigen::MatrixXd S = cyclic_shift(n);
  DenseOperator op(S);  // holds a reference
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
  const Eigen::VectorXd b = Eigen::VectorXd::Unit(n, 0);
  try {
    solver.solve(&op, {}, b, x, 7);
    ADD_FAILURE() << "no fault";
  } catch (const NumericalFault& f) {
    EXPECT_EQ(f.step(), 7);
    const std::string m = f.what();
    EXPECT_NE(m.find("GMRES stagnated at relative residual 1 after 3 iterations"), std::string::npos) << m;
    EXPECT_NE(m.find("the largest residual is at ring #0"), std::string::npos) << m;  // r = b = e_1
  }
  // Column 2 = column 0 + column 1: the zero pivot is at column 2.
  Eigen::MatrixXd A = random_matrix(5, 11);
  A.col(2) = A.col(0) + A.col(1);
  LinearOptions lu;
  CirculationSolver direct(lu, {}, Eigen::VectorXd::Ones(5));
  direct.factorize(A);
  try {
    direct.solve(nullptr, {}, Eigen::VectorXd::Ones(5), x, 0);
    ADD_FAILURE() << "no fault";
  } catch (const NumericalFault& f) {
    const std::string m = f.what();
    EXPECT_NE(m.find("step 0: the influence matrix is singular"), std::string::npos) << m;
    EXPECT_NE(m.find("its most nearly dependent column is bound ring 3"), std::string::npos) << m;
  }
}

// The condition watch: a matrix whose condition grows by more than 10^6 after the first
// factorisation (bodies closing in on each other) stops the run; one that stays put does not.
TEST(CirculationSolver, AConditionEstimateThatExplodesIsAFault) {
  LinearOptions lu;
  CirculationSolver solver(lu, {}, Eigen::VectorXd::Ones(4));
  Eigen::VectorXd x;
  const Eigen::VectorXd b = Eigen::VectorXd::Ones(4);
  Eigen::MatrixXd A = Eigen::MatrixXd::Identity(4, 4);
  solver.factorize(A);
  solver.solve(nullptr, {}, b, x, 0);
  A(3, 3) = 1e-5;  // condition 1e5: allowed
  solver.factorize(A);
  solver.solve(nullptr, {}, b, x, 1);
  EXPECT_NEAR(solver.min_rcond(), 1e-5, 1e-6);
  A(3, 3) = 1e-7;  // condition 1e7, 10^7 times the first
  solver.factorize(A);
  try {
    solver.solve(nullptr, {}, b, x, 2);
    ADD_FAILURE() << "no fault";
  } catch (const NumericalFault& f) {
    const std::string m = f.what();
    EXPECT_NE(m.find("step 2: the influence matrix's condition estimate grew from 1 at step 0 to 1e+07"), std::string::npos) << m;
    EXPECT_NE(m.find("bound ring 4"), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace fastwake
