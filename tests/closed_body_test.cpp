// Closed bodies (issue 5): the closed-mesh check, the sphere in uniform flow against potential
// flow, and the agreement of the pinned dense LU with GMRES on the singular system.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "core/closed_body.hpp"
#include "solvers/steady.hpp"

namespace fastwake {
namespace {

struct SphereErrors {
  double velocity_rms = 0;  ///< RMS over panels of |V_s − 1.5 P_t(V∞)| / V∞
  double cp_rms = 0;        ///< RMS of Cp − (1 − 2.25 sin²θ)
  double force = 0;         ///< |F| / (q π R²)
  SteadySolution sol;
};

SphereErrors sphere_errors(const SphereParams& p, const LinearOptions& lin = {}) {
  SteadyOptions opt;
  opt.placement = LatticePlacement::MeshCoincident;
  opt.kernel.model = CoreModel::Singular;
  opt.wake_length = 1.0;
  opt.linear = lin;
  ReferenceValues ref;
  ref.area = kPi * p.radius * p.radius;
  const Vec3 vinf(1, 0, 0);
  SphereErrors e;
  e.sol = solve_steady({make_sphere(p, "sphere", "sphere")}, vinf, opt, ref);
  const Lattice& L = e.sol.lattices[0];
  double sv = 0, sc = 0, sa = 0;
  for (int i = 0; i < L.num_rings(); ++i) {
    const Vec3 n = L.normals.col(i);
    const Vec3 exact = 1.5 * (vinf - vinf.dot(n) * n);
    const double a = L.areas(i);
    sv += a * (Vec3(e.sol.closed_flow[0].velocity.col(i)) - exact).squaredNorm();
    sc += a * std::pow(e.sol.closed_flow[0].cp(i) - (1.0 - exact.squaredNorm()), 2);
    sa += a;
  }
  e.velocity_rms = std::sqrt(sv / sa);
  e.cp_rms = std::sqrt(sc / sa);
  e.force = e.sol.total.force.norm() / (ref.dynamic_pressure() * ref.area);
  return e;
}

double order(double coarse, double fine) { return std::log2(coarse / fine); }

TEST(ClosedMesh, GeneratedSpheresAreClosedWithOutwardNormals) {
  for (SphereMesh kind : {SphereMesh::LatLong, SphereMesh::CubeSphere}) {
    SphereParams p;
    p.mesh = kind;
    p.radius = 2.0;
    p.center = Vec3(1, -2, 3);
    p.latitude_panels = 12;
    p.longitude_panels = 20;
    p.cube_divisions = 6;
    const Surface s = make_sphere(p, "s", "s");
    EXPECT_EQ(s.mesh.num_panels(), p.num_panels());
    EXPECT_NO_THROW(s.mesh.validate());
    const ClosedMeshCheck c = check_closed_mesh(s.mesh);
    EXPECT_EQ(c.problem(), "");
    EXPECT_LT(c.area_vector.norm(), 1e-12 * c.total_area);
    // An inscribed polyhedron: a little less than the sphere's volume (about the origin too,
    // since the divergence-theorem volume does not depend on where the sphere sits).
    const double exact = 4.0 / 3.0 * kPi * 8.0;
    EXPECT_LT(c.volume, exact);
    EXPECT_GT(c.volume, 0.95 * exact) << c.volume;
    // Every normal points away from the centre.
    const PanelGeometry g = panel_geometry(s.mesh.nodes, s.mesh.panels);
    for (int i = 0; i < s.mesh.num_panels(); ++i)
      ASSERT_GT(Vec3(g.normals.col(i)).dot(Vec3(g.centroids.col(i)) - p.center), 0.9 * p.radius) << "panel " << i;
  }
}

TEST(ClosedMesh, RejectsHolesFlippedPanelsAndInwardNormals) {
  SphereParams p;
  p.latitude_panels = 8;
  p.longitude_panels = 12;
  const Mesh good = make_sphere(p, "s", "s").mesh;

  Mesh flipped_one = good;  // one quad walked the other way round
  flipped_one.panels.col(20) = good.panels.col(20).reverse().eval();
  EXPECT_NE(check_closed_mesh(flipped_one).problem().find("inconsistent normals"), std::string::npos)
      << check_closed_mesh(flipped_one).problem();

  Mesh inward = good;  // every panel reversed: consistent, but the normals point in
  for (int i = 0; i < inward.num_panels(); ++i) {
    const Eigen::Vector4i q = good.panels.col(i);
    inward.panels.col(i) = q(2) == q(3) ? Eigen::Vector4i(q(0), q(2), q(1), q(1)) : Eigen::Vector4i(q.reverse());
  }
  const ClosedMeshCheck in = check_closed_mesh(inward);
  EXPECT_LT(in.volume, 0);
  EXPECT_NE(in.problem().find("volume"), std::string::npos) << in.problem();

  Mesh holed = good;  // one panel missing
  holed.panels = good.panels.leftCols(good.num_panels() - 1);
  EXPECT_NE(check_closed_mesh(holed).problem().find("not closed"), std::string::npos)
      << check_closed_mesh(holed).problem();
}

// Surface velocity of a unit sphere in V∞ = (1, 0, 0) against potential flow,
// V_s = 1.5·P_t(V∞) (|V_s| = 1.5 V∞ sin θ) and Cp = 1 − 2.25 sin²θ. Measured (area-weighted
// RMS over the panels, pinned dense LU):
//   lat-long 8×16 / 16×32 / 32×64 (128 / 512 / 2048 panels):
//     velocity 0.0486 / 0.0307 / 0.0178, Cp 0.126 / 0.0771 / 0.0441, observed order 0.66, 0.79
//   cube sphere 6·4² / 6·8² / 6·16² (96 / 384 / 1536 panels):
//     velocity 0.0649 / 0.0395 / 0.0225, Cp 0.171 / 0.104 / 0.0580, observed order 0.72, 0.81
// First order in the panel size (the velocity of a ring lattice at its own control points; the
// thesis also finds the tangential velocity under-predicted). With the Green–Gauss jump of the
// lifting-surface loads instead of the least-squares gradient the cube sphere converges at
// order ≈ 0.5 only (0.097 / 0.061 / 0.040 / 0.028 up to 6144 panels); with the jump's sign
// reversed or the induced velocity left out the error is O(1).
TEST(Sphere, SurfaceVelocityAndPressureConvergeToPotentialFlow) {
  struct Level {
    SphereParams p;
    double max_velocity_error;
  };
  for (SphereMesh kind : {SphereMesh::LatLong, SphereMesh::CubeSphere}) {
    std::vector<SphereErrors> e;
    for (int n : {1, 2, 4}) {
      SphereParams p;
      p.mesh = kind;
      p.latitude_panels = 8 * n;
      p.longitude_panels = 16 * n;
      p.cube_divisions = 4 * n;
      e.push_back(sphere_errors(p));
      EXPECT_LT(e.back().force, 1e-10) << "d'Alembert: |F|/(q pi R^2) = " << e.back().force;
    }
    const char* name = kind == SphereMesh::LatLong ? "lat-long" : "cube sphere";
    for (size_t k = 1; k < e.size(); ++k) {
      EXPECT_GT(order(e[k - 1].velocity_rms, e[k].velocity_rms), 0.6)
          << name << ": velocity error " << e[k - 1].velocity_rms << " -> " << e[k].velocity_rms;
      EXPECT_GT(order(e[k - 1].cp_rms, e[k].cp_rms), 0.6) << name << ": Cp error " << e[k - 1].cp_rms << " -> " << e[k].cp_rms;
    }
    EXPECT_LT(e.back().velocity_rms, 0.025) << name;
    EXPECT_LT(e.back().cp_rms, 0.065) << name;
    // The rings carry the negative surface potential: G = −Φ + c = −1.5 x + c on the unit sphere.
    const SteadySolution& s = e.back().sol;
    const Lattice& L = s.lattices[0];
    Eigen::VectorXd dev(L.num_rings());
    for (int i = 0; i < L.num_rings(); ++i) dev(i) = s.G(i) + 1.5 * L.control_points(0, i);
    EXPECT_LT((dev.array() - dev.mean()).abs().maxCoeff(), 0.05) << name;
  }
}

/// Relative difference of the segment circulations (each physical segment's net G⁺ − G⁻).
double segment_difference(const SteadySolution& a, const SteadySolution& b) {
  Segments sa, sb;
  a.system.fill_segments(a.G, {}, sa);
  b.system.fill_segments(b.G, {}, sb);
  const Eigen::Map<const Eigen::VectorXd> ga(sa.gamma.data(), static_cast<Eigen::Index>(sa.gamma.size())),
      gb(sb.gamma.data(), static_cast<Eigen::Index>(sb.gamma.size()));
  return (gb - ga).norm() / ga.norm();
}

// The pinned dense LU and GMRES on the singular system give the same segment circulations and
// surface velocities (measured 1e-14 … 1e-13 at tolerance 1e-12); the ring circulations differ
// by a constant only. Iterations on the 512-panel lat-long sphere: 12 without preconditioner,
// 7 with the near-field one.
TEST(Sphere, LuAndGmresAgree) {
  SphereParams p;
  p.latitude_panels = 16;
  p.longitude_panels = 32;
  const SphereErrors lu = sphere_errors(p);
  EXPECT_GT(lu.sol.rcond, 1e-6) << "the pinned matrix should be well conditioned";
  for (auto pre : {GmresPreconditioner::None, GmresPreconditioner::NearField})
    for (auto mv : {GmresMatvec::Dense, GmresMatvec::Fast}) {
      LinearOptions lin;
      lin.kind = LinearSolverKind::Gmres;
      lin.gmres.tolerance = 1e-12;
      lin.gmres.preconditioner = pre;
      lin.gmres.matvec = mv;
      const SphereErrors g = sphere_errors(p, lin);
      const std::string what = std::string(to_string(pre)) + ", " + std::string(to_string(mv));
      EXPECT_TRUE(g.sol.linear.converged) << what << ": residual " << g.sol.linear.last_residual;
      EXPECT_LT(g.sol.linear.last_iterations, 40) << what;
      EXPECT_LT(segment_difference(lu.sol, g.sol), 1e-8) << what;
      const double vel = (g.sol.closed_flow[0].velocity - lu.sol.closed_flow[0].velocity).norm() /
                         lu.sol.closed_flow[0].velocity.norm();
      EXPECT_LT(vel, 1e-8) << what;
      const Eigen::VectorXd d = g.sol.G - lu.sol.G;
      EXPECT_LT((d.array() - d.mean()).abs().maxCoeff(), 1e-8 * lu.sol.G.cwiseAbs().maxCoeff()) << what;
    }
}

// A fuselage (elliptic nose, ogive tail: no fore–aft symmetry). Its discrete system is not exactly
// consistent (the uniform transpiration s that PinnedLU and the gauged GMRES absorb is non-zero,
// unlike the sphere's), so this is where a bare pin would fail: measured, pinning the first
// (tip) panel without the consistency step gave Cp = −6537 at the nose and CD = −4.5 at 48 × 32.
// With it, lu and gmres agree, and the drag (d'Alembert: 0) falls at first order:
// CD = 0.0676 / 0.0364 / 0.0189 at 24 × 16 / 48 × 32 / 96 × 64 panels (frontal area).
TEST(Fuselage, ClosedMeshLuGmresAgreementAndDrag) {
  FuselageParams p;
  p.length = 4.0;
  p.max_diameter = 0.5;
  p.nose_length = 1.0;
  p.tail_length = 1.5;
  p.axial_panels = 24;
  p.circumferential_panels = 16;
  const ClosedMeshCheck c = check_closed_mesh(make_fuselage(p, "f", "f").mesh);
  EXPECT_EQ(c.problem(), "");
  FuselageParams tall = p;
  tall.height_ratio = 1.3;
  EXPECT_NEAR(check_closed_mesh(make_fuselage(tall, "f", "f").mesh).volume, 1.3 * c.volume, 1e-12 * c.volume);

  auto solve = [](const FuselageParams& fp, LinearSolverKind kind) {
    SteadyOptions opt;
    opt.placement = LatticePlacement::MeshCoincident;
    opt.kernel.model = CoreModel::Singular;
    opt.wake_length = 1.0;
    opt.linear.kind = kind;
    opt.linear.gmres.tolerance = 1e-12;
    ReferenceValues ref;
    ref.area = kPi * 0.25 * fp.max_diameter * fp.max_diameter;
    return solve_steady({make_fuselage(fp, "f", "f")}, Vec3(1, 0, 0), opt, ref);
  };
  const SteadySolution lu = solve(p, LinearSolverKind::Lu);
  const SteadySolution gm = solve(p, LinearSolverKind::Gmres);
  EXPECT_TRUE(gm.linear.converged) << gm.linear.last_residual;
  EXPECT_LT(segment_difference(lu, gm), 1e-8);
  EXPECT_LT((gm.closed_flow[0].velocity - lu.closed_flow[0].velocity).norm() / lu.closed_flow[0].velocity.norm(), 1e-8);
  ASSERT_EQ(lu.transpiration.size(), 1);
  EXPECT_GT(std::abs(lu.transpiration(0)), 1e-8) << "an asymmetric body's system is not exactly consistent";
  EXPECT_LT(std::abs(lu.transpiration(0)), 1e-2);
  EXPECT_NEAR(gm.transpiration(0), lu.transpiration(0), 1e-8);
  // Stagnation at the nose: the largest Cp approaches 1 and sits at the tip.
  Eigen::Index k = 0;
  EXPECT_GT(lu.closed_flow[0].cp.maxCoeff(&k), 0.7);  // 0.748 at 24 × 16, 0.906 at 48 × 32
  EXPECT_LT(lu.lattices[0].control_points(0, k), 0.05);
  const double q = 0.5, area = kPi * 0.0625;
  const double cd_coarse = lu.total.force.x() / (q * area);
  FuselageParams fine = p;
  fine.axial_panels *= 2;
  fine.circumferential_panels *= 2;
  const double cd_fine = solve(fine, LinearSolverKind::Gmres).total.force.x() / (q * area);
  EXPECT_LT(std::abs(cd_coarse), 0.1);
  EXPECT_GT(order(std::abs(cd_coarse), std::abs(cd_fine)), 0.7) << cd_coarse << " -> " << cd_fine;
  EXPECT_LT(std::abs(lu.total.force.y()) + std::abs(lu.total.force.z()), 1e-12) << "axisymmetric: no side force or lift";
}

TEST(Sphere, SymmetricSystemIsConsistent) {
  SphereParams p;
  p.latitude_panels = 8;
  p.longitude_panels = 16;
  const SphereErrors e = sphere_errors(p);
  ASSERT_EQ(e.sol.transpiration.size(), 1);
  EXPECT_LT(std::abs(e.sol.transpiration(0)), 1e-13);
}

}  // namespace
}  // namespace fastwake

