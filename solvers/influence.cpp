#include "solvers/influence.hpp"

#include <stdexcept>

namespace fastwake {

void assemble_influence(const SegmentKernel& kernel, const VortexSystem& sys, const std::vector<int>& ring_to_column,
                        const Points& control_points, const Points& normals, double rc_bound, double rc_wake,
                        Eigen::MatrixXd& A) {
  if (static_cast<int>(ring_to_column.size()) != sys.num_rings)
    throw std::invalid_argument("assemble_influence: ring_to_column needs one entry per ring");
  // With image planes each segment's images follow it in the same columns: one column sums a ring
  // and its images.
  struct Item {
    Vec3 a, b;
    int plus, minus;
    double rc;
  };
  std::vector<Item> items;
  items.reserve(sys.segments.size());
  for (const auto& s : sys.segments) {
    const int cp = s.plus >= 0 ? ring_to_column[static_cast<size_t>(s.plus)] : -1;
    const int cm = s.minus >= 0 ? ring_to_column[static_cast<size_t>(s.minus)] : -1;
    if (cp == cm) continue;  // both known, or the same unknown on both sides: no net influence
    const double rc = sys.is_bound(s.plus) ? rc_bound : rc_wake;
    const Vec3 a = sys.nodes.col(s.a), b = sys.nodes.col(s.b);
    items.push_back({a, b, cp, cm, rc});
    // An image a' → b' with −Γ is the segment b' → a' with +Γ.
    for (int k = 1; k <= sys.images.count(); ++k) {
      const Vec3 ka = sys.images.reflect(k, a), kb = sys.images.reflect(k, b);
      if (sys.images.reversed(k)) items.push_back({kb, ka, cp, cm, rc});
      else items.push_back({ka, kb, cp, cm, rc});
    }
  }
  const Eigen::Index rows = control_points.cols();
#pragma omp parallel for schedule(dynamic, 16)
  for (Eigen::Index i = 0; i < rows; ++i) {
    const Vec3 x = control_points.col(i), n = normals.col(i);
    for (const Item& it : items) {
      const double un = n.dot(kernel.velocity(x, it.a, it.b, 1.0, it.rc));
      if (it.plus >= 0) A(i, it.plus) += un;
      if (it.minus >= 0) A(i, it.minus) -= un;
    }
  }
}

void DenseLU::factorize(const Eigen::MatrixXd& A) {
  lu_.compute(A);
  factorized_ = true;
  ++count_;
}

Eigen::VectorXd DenseLU::solve(const Eigen::VectorXd& b) const {
  if (!factorized_) throw std::logic_error("DenseLU::solve before factorize");
  return lu_.solve(b);
}

}  // namespace fastwake
