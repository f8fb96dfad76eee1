#include "solvers/linear.hpp"

#include <cmath>
#include <stdexcept>

namespace fastwake {

std::string_view to_string(LinearSolverKind k) { return k == LinearSolverKind::Lu ? "lu" : "gmres"; }
std::string_view to_string(GmresMatvec m) { return m == GmresMatvec::Dense ? "dense" : "fmm"; }
std::string_view to_string(GmresPreconditioner p) { return p == GmresPreconditioner::NearField ? "near-field" : "none"; }

std::string GmresOptions::validate() const {
  if (!(tolerance > 0 && tolerance < 1)) return "gmres tolerance must be in (0, 1)";
  if (restart < 1) return "gmres restart must be at least 1";
  if (max_iterations < 1) return "gmres max_iterations must be at least 1";
  if (!(near_radius > 0)) return "gmres near-field radius must be positive";
  return {};
}

InfluenceOperator::InfluenceOperator(VelocityEvaluator& evaluator, const VortexSystem& sys,
                                     std::vector<int> ring_to_column, const Points& control_points,
                                     const Points& normals, double rc_bound, double rc_wake)
    : eval_(evaluator), cps_(control_points), normals_(normals) {
  if (static_cast<int>(ring_to_column.size()) != sys.num_rings)
    throw std::invalid_argument("InfluenceOperator: ring_to_column needs one entry per ring");
  std::vector<const VortexSystem::Segment*> kept;
  for (const auto& s : sys.segments) {
    const int cp = s.plus >= 0 ? ring_to_column[static_cast<size_t>(s.plus)] : -1;
    const int cm = s.minus >= 0 ? ring_to_column[static_cast<size_t>(s.minus)] : -1;
    if (cp == cm) continue;
    items_.push_back({cp, cm});
    kept.push_back(&s);
  }
  segs_.resize(kept.size());
  for (size_t i = 0; i < kept.size(); ++i)
    segs_.set(i, sys.nodes.col(kept[i]->a), sys.nodes.col(kept[i]->b), 0.0,
              sys.is_bound(kept[i]->plus) ? rc_bound : rc_wake);
}

void InfluenceOperator::apply(const Eigen::VectorXd& x, Eigen::VectorXd& y) {
  for (size_t i = 0; i < items_.size(); ++i)
    segs_.gamma[i] = (items_[i].plus >= 0 ? x(items_[i].plus) : 0.0) - (items_[i].minus >= 0 ? x(items_[i].minus) : 0.0);
  eval_.induced_velocity(segs_, cps_, u_);
  y.resize(cps_.cols());
  for (Eigen::Index i = 0; i < cps_.cols(); ++i) y(i) = u_.col(i).dot(normals_.col(i));
}

Gmres::Gmres(Eigen::Index n, int restart)
    : m_(restart),
      V_(n, restart + 1),
      H_(Eigen::MatrixXd::Zero(restart + 1, restart)),
      cs_(restart),
      sn_(restart),
      g_(restart + 1),
      y_(restart),
      w_(n),
      z_(n),
      r_(n) {}

Gmres::Result Gmres::solve(LinearOperator& A, Preconditioner* M, const Eigen::VectorXd& b, Eigen::VectorXd& x,
                           double tolerance, int max_iterations, void (*project)(void*, Eigen::VectorXd&),
                           void* project_data) {
  Result res;
  const double bnorm = b.norm();
  if (bnorm == 0) {
    x.setZero();
    res.converged = true;
    return res;
  }
  const double target = tolerance * bnorm;
  auto precondition = [&](const Eigen::VectorXd& in, Eigen::VectorXd& out) {
    if (M) M->apply(in, out);
    else out = in;
    if (project) project(project_data, out);
  };
  A.apply(x, w_);
  r_ = b - w_;
  double beta = r_.norm();
  while (true) {
    if (beta <= target || res.iterations >= max_iterations) break;
    V_.col(0) = r_ / beta;
    g_.setZero();
    g_(0) = beta;
    int k = 0;
    for (; k < m_ && res.iterations < max_iterations; ++k) {
      w_ = V_.col(k);
      precondition(w_, z_);
      A.apply(z_, w_);
      ++res.iterations;
      for (int i = 0; i <= k; ++i) {
        H_(i, k) = w_.dot(V_.col(i));
        w_ -= H_(i, k) * V_.col(i);
      }
      const double h = w_.norm();
      H_(k + 1, k) = h;
      for (int i = 0; i < k; ++i) {  // previous rotations
        const double t = cs_(i) * H_(i, k) + sn_(i) * H_(i + 1, k);
        H_(i + 1, k) = -sn_(i) * H_(i, k) + cs_(i) * H_(i + 1, k);
        H_(i, k) = t;
      }
      const double d = std::hypot(H_(k, k), H_(k + 1, k));
      cs_(k) = d > 0 ? H_(k, k) / d : 1.0;
      sn_(k) = d > 0 ? H_(k + 1, k) / d : 0.0;
      H_(k, k) = d;
      H_(k + 1, k) = 0;
      g_(k + 1) = -sn_(k) * g_(k);
      g_(k) = cs_(k) * g_(k);
      if (h > 0) V_.col(k + 1) = w_ / h;
      if (std::abs(g_(k + 1)) <= target || h == 0) {
        ++k;
        break;
      }
    }
    // x += M⁻¹ V y with H y = g (upper triangular).
    y_.head(k) = g_.head(k);
    H_.topLeftCorner(k, k).triangularView<Eigen::Upper>().solveInPlace(y_.head(k));
    w_.noalias() = V_.leftCols(k) * y_.head(k);
    precondition(w_, z_);
    x += z_;
    A.apply(x, w_);
    r_ = b - w_;
    const double beta_new = r_.norm();
    if (!(beta_new < beta * (1 - 1e-12)) && beta_new > target) {  // stagnation: no progress in a whole cycle
      beta = beta_new;
      break;
    }
    beta = beta_new;
  }
  res.residual = beta / bnorm;
  res.converged = beta <= target;
  return res;
}

void remove_closed_means(const std::vector<ClosedBlock>& blocks, Eigen::VectorXd& x) {
  for (const ClosedBlock& c : blocks) x.segment(c.first, c.count).array() -= x.segment(c.first, c.count).mean();
}

void pin_closed_rows(const std::vector<ClosedBlock>& blocks, Eigen::MatrixXd& A, Eigen::VectorXd* b) {
  for (const ClosedBlock& c : blocks) {
    const int r = c.first;
    double d = std::abs(A(r, r));
    if (!(d > 0)) d = 1.0;
    A.row(r).setZero();
    A(r, r) = d;
    if (b) (*b)(r) = 0.0;
  }
}

}  // namespace fastwake
