// The linear solvers of solvers/linear.hpp on small matrices with known answers: restarted GMRES
// against LU, and the closed-surface treatment of a singular, slightly inconsistent system.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <random>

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
