#include "solvers/linear.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

namespace fastwake {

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
    : cps_(control_points), normals_(normals) {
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
  // With image planes, each kept segment's images follow it, those with reversed circulation
  // walked the other way (b' → a' with +Γ), so that every copy takes the segment's own Γ.
  const int images = sys.images.count();
  per_ = static_cast<size_t>(1 + images);
  const size_t per = per_;
  segs_.resize(per * kept.size());
  for (size_t i = 0; i < kept.size(); ++i) {
    const Vec3 a = sys.nodes.col(kept[i]->a), b = sys.nodes.col(kept[i]->b);
    const double rc = sys.is_bound(kept[i]->plus) ? rc_bound : rc_wake;
    segs_.set(per * i, a, b, 0.0, rc);
    for (int k = 1; k <= images; ++k) {
      const Vec3 ka = sys.images.reflect(k, a), kb = sys.images.reflect(k, b);
      if (sys.images.reversed(k)) segs_.set(per * i + k, kb, ka, 0.0, rc);
      else segs_.set(per * i + k, ka, kb, 0.0, rc);
    }
  }
  plan_ = evaluator.plan(segs_, cps_);
}

void InfluenceOperator::apply(const Eigen::VectorXd& x, Eigen::VectorXd& y) {
  for (size_t i = 0; i < items_.size(); ++i) {
    const double g = (items_[i].plus >= 0 ? x(items_[i].plus) : 0.0) - (items_[i].minus >= 0 ? x(items_[i].minus) : 0.0);
    for (size_t k = 0; k < per_; ++k) segs_.gamma[per_ * i + k] = g;
  }
  plan_->apply(segs_.gamma.data(), u_);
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
                           double tolerance, int max_iterations) {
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
    if (!(beta_new < beta * (1 - 1e-12)) && beta_new > target) {  // no progress in this cycle
      beta = beta_new;
      res.stagnated = k == m_;  // a whole cycle (not one cut short by max_iterations)
      break;
    }
    beta = beta_new;
  }
  res.residual = beta / bnorm;
  res.converged = beta <= target;
  return res;
}

ClosedBlock closed_block(int first, int count, const Eigen::VectorXd& areas) {
  Eigen::Index k = 0;
  areas.maxCoeff(&k);
  return {first, count, first + static_cast<int>(k)};
}

void PinnedLU::factorize(const Eigen::MatrixXd& A, const std::vector<ClosedBlock>& blocks) {
  m_ = A;
  finish(blocks);
}

void PinnedLU::factorize(Eigen::MatrixXd&& A, const std::vector<ClosedBlock>& blocks) {
  m_ = std::move(A);
  finish(blocks);
}

void PinnedLU::finish(const std::vector<ClosedBlock>& blocks) {
  blocks_ = blocks;
  // Keep the true rows of the pinned rings for the left null vectors, then pin: row r → d·e_r.
  std::vector<Eigen::VectorXd> rows;
  for (const ClosedBlock& c : blocks_) {
    rows.push_back(m_.row(c.pinned).transpose());
    double d = std::abs(m_(c.pinned, c.pinned));
    if (!(d > 0)) d = 1.0;
    m_.row(c.pinned).setZero();
    m_(c.pinned, c.pinned) = d;
  }
  lu_.reset();
  lu_.emplace(m_);
  ++count_;
  // w_b: w_b(r_b) = 1, w_b(r_c) = 0, and for the other rows the y of P^T y = −A(r_b, :)^T, so that
  // w_b^T A = 0 on every column except the pinned ones (which follow, the blocks' columns summing to 0).
  w_.clear();
  const size_t nb = blocks_.size();
  W_.resize(static_cast<Eigen::Index>(nb), static_cast<Eigen::Index>(nb));
  for (size_t b = 0; b < nb; ++b) {
    Eigen::VectorXd w = lu_->transpose().solve(Eigen::VectorXd(-rows[b]));
    for (const ClosedBlock& c : blocks_) w(c.pinned) = 0.0;
    w(blocks_[b].pinned) = 1.0;
    w_.push_back(w);
  }
  for (size_t b = 0; b < nb; ++b)
    for (size_t c = 0; c < nb; ++c)
      W_(static_cast<Eigen::Index>(b), static_cast<Eigen::Index>(c)) =
          w_[b].segment(blocks_[c].first, blocks_[c].count).sum();
}

int PinnedLU::weakest_column() const {
  if (!lu_) return -1;
  const Eigen::MatrixXd& lu = lu_->matrixLU();
  int weakest = 0;
  double smallest = std::numeric_limits<double>::infinity();
  for (Eigen::Index k = 0; k < lu.cols(); ++k) {
    double ratio = std::abs(lu(k, k));
    if (std::isnan(ratio)) ratio = 0;  // after a zero pivot: the first zero is the place
    if (ratio < smallest) {
      smallest = ratio;
      weakest = static_cast<int>(k);
    }
  }
  return weakest;
}

Eigen::VectorXd PinnedLU::solve(const Eigen::VectorXd& b) {
  if (!lu_) throw std::logic_error("PinnedLU::solve before factorize");
  Eigen::VectorXd rhs = b;
  const Eigen::Index nb = static_cast<Eigen::Index>(blocks_.size());
  s_ = Eigen::VectorXd::Zero(nb);
  if (nb > 0) {
    Eigen::VectorXd wb(nb);
    for (Eigen::Index k = 0; k < nb; ++k) wb(k) = w_[static_cast<size_t>(k)].dot(b);
    s_ = W_.fullPivLu().solve(wb);
    for (Eigen::Index k = 0; k < nb; ++k) {
      const ClosedBlock& c = blocks_[static_cast<size_t>(k)];
      rhs.segment(c.first, c.count).array() -= s_(k);
    }
    for (const ClosedBlock& c : blocks_) rhs(c.pinned) = 0.0;
  }
  return lu_->solve(rhs);
}

void GaugedPreconditioner::apply(const Eigen::VectorXd& r, Eigen::VectorXd& z) {
  t_ = r;
  c_.assign(blocks_.size(), 0.0);
  for (size_t k = 0; k < blocks_.size(); ++k) {
    const ClosedBlock& b = blocks_[k];
    const auto a = areas_.segment(b.first, b.count);
    c_[k] = a.dot(r.segment(b.first, b.count)) / a.sum();
    t_.segment(b.first, b.count).array() -= c_[k];
  }
  if (inner_) inner_->apply(t_, z);
  else z = t_;
  for (size_t k = 0; k < blocks_.size(); ++k) {
    const ClosedBlock& b = blocks_[k];
    z.segment(b.first, b.count).array() += c_[k] - z.segment(b.first, b.count).mean();
  }
}

}  // namespace fastwake
