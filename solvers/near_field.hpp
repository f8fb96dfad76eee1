#pragma once
// Near-field preconditioner for GMRES: the influence entries A(i, j) of the rings j whose control
// points lie within `radius` of control point i (neighbours from core/point_search), as a sparse
// matrix factorised once by SuiteSparse UMFPACK (Eigen's UmfPackSupport; Eigen's SparseLU when
// FastWake is built without SuiteSparse). The only unit that includes SuiteSparse.
#include <memory>
#include <stdexcept>
#include <string_view>

#include "core/vortex.hpp"
#include "core/vortex_system.hpp"
#include "solvers/linear.hpp"

namespace fastwake {

/// The near-field matrix could not be factorised (it is singular: coincident rings).
class SingularNearField : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class NearFieldPreconditioner final : public Preconditioner {
 public:
  /// rings: 4×P ring corners (indices into `nodes`; a triangle repeats its last node), one ring
  /// per control point, unit circulation each; rc: core radius of the bound segments.
  NearFieldPreconditioner(const SegmentKernel& kernel, const Points& nodes, const Quads& rings,
                          const Points& control_points, const Points& normals, double rc, double radius);
  ~NearFieldPreconditioner() override;
  void apply(const Eigen::VectorXd& r, Eigen::VectorXd& z) override;
  int nonzeros() const;
  /// "umfpack" or "eigen-sparselu".
  static std::string_view factorization();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// The near field of every bound ring of `sys` (lattices in system order), the radius
/// `radius_factor` mean panel sizes √(area / rings).
std::unique_ptr<NearFieldPreconditioner> make_near_field(const SegmentKernel& kernel, const std::vector<Lattice>& lattices,
                                                         const VortexSystem& sys, const Points& control_points,
                                                         const Points& normals, double rc, double radius_factor);

}  // namespace fastwake
