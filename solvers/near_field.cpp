#include "solvers/near_field.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Sparse>
#ifdef FASTWAKE_HAVE_UMFPACK
#include <Eigen/UmfPackSupport>
#else
#include <Eigen/SparseLU>
#endif

#include "core/point_search.hpp"

namespace fastwake {

struct NearFieldPreconditioner::Impl {
  Eigen::SparseMatrix<double> M;
#ifdef FASTWAKE_HAVE_UMFPACK
  Eigen::UmfPackLU<Eigen::SparseMatrix<double>> lu;
#else
  Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
#endif
};

std::string_view NearFieldPreconditioner::factorization() {
#ifdef FASTWAKE_HAVE_UMFPACK
  return "umfpack";
#else
  return "eigen-sparselu";
#endif
}

NearFieldPreconditioner::NearFieldPreconditioner(const SegmentKernel& kernel, const Points& nodes, const Quads& rings,
                                                 const Points& control_points, const Points& normals, double rc,
                                                 double radius)
    : impl_(std::make_unique<Impl>()) {
  const Eigen::Index n = control_points.cols();
  const NeighbourLists nb = radius_neighbours(control_points, control_points, radius);
  std::vector<double> values(nb.index.size());
#pragma omp parallel for schedule(dynamic, 64)
  for (Eigen::Index i = 0; i < n; ++i) {
    const Vec3 x = control_points.col(i), nrm = normals.col(i);
    for (int k = nb.offset[static_cast<size_t>(i)]; k < nb.offset[static_cast<size_t>(i) + 1]; ++k) {
      const int j = nb.index[static_cast<size_t>(k)];
      Vec3 u = Vec3::Zero();
      for (int e = 0; e < 4; ++e) {
        const int a = rings(e, j), b = rings((e + 1) % 4, j);
        if (a != b) u += kernel.velocity(x, nodes.col(a), nodes.col(b), 1.0, rc);
      }
      values[static_cast<size_t>(k)] = nrm.dot(u);
    }
  }
  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(values.size());
  for (Eigen::Index i = 0; i < n; ++i)
    for (int k = nb.offset[static_cast<size_t>(i)]; k < nb.offset[static_cast<size_t>(i) + 1]; ++k)
      trip.emplace_back(static_cast<int>(i), nb.index[static_cast<size_t>(k)], values[static_cast<size_t>(k)]);
  impl_->M.resize(n, n);
  impl_->M.setFromTriplets(trip.begin(), trip.end());
  impl_->M.makeCompressed();
  impl_->lu.compute(impl_->M);
  if (impl_->lu.info() != Eigen::Success)
    throw SingularNearField("the near-field preconditioner's sparse factorisation failed: its matrix is singular");
}

NearFieldPreconditioner::~NearFieldPreconditioner() = default;

void NearFieldPreconditioner::apply(const Eigen::VectorXd& r, Eigen::VectorXd& z) { z = impl_->lu.solve(r); }

std::unique_ptr<NearFieldPreconditioner> make_near_field(const SegmentKernel& kernel, const std::vector<Lattice>& lattices,
                                                         const VortexSystem& sys, const Points& control_points,
                                                         const Points& normals, double rc, double radius_factor) {
  const int nb = sys.num_bound_rings;
  Quads rings(4, nb);
  double area = 0;
  for (size_t s = 0; s < lattices.size(); ++s) {
    rings.middleCols(sys.bound_offset[s], lattices[s].num_rings()) = lattices[s].rings.array() + sys.lattice_node_offset[s];
    area += lattices[s].areas.sum();
  }
  const double h = std::sqrt(area / std::max(1, nb));
  return std::make_unique<NearFieldPreconditioner>(kernel, sys.nodes, rings, control_points, normals, rc, radius_factor * h);
}

int NearFieldPreconditioner::nonzeros() const { return static_cast<int>(impl_->M.nonZeros()); }

}  // namespace fastwake
