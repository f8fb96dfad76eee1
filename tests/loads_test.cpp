// Pressure-jump loads (core/loads.hpp): signs pinned against physics, and the integrated
// pressure-jump force cross-checked against the Kutta–Joukowski force on the bound segments.
#include <gtest/gtest.h>

#include <cstdio>

#include "core/generators.hpp"
#include "core/loads.hpp"
#include "solvers/steady.hpp"

namespace fastwake {
namespace {

SteadySolution plate_solution(double alpha_deg, int nc = 6, int ns = 24) {
  FlatPlateParams p;
  p.span = 5.0;
  p.alpha_deg = alpha_deg;
  p.chordwise_panels = nc;
  p.spanwise_panels = ns;
  p.spanwise_spacing = Spacing::Cosine;
  ReferenceValues ref;
  ref.area = 5.0;
  SteadyOptions opt;
  opt.kernel.model = CoreModel::Singular;
  opt.wake_length = 150.0;
  return solve_steady({make_flat_plate(p, "plate", "plate")}, Vec3(1, 0, 0), opt, ref);
}

TEST(Loads, LiftingPlateHasNegativeRingCirculationAndPositivePressureJump) {
  // Rings turn positively about the upward normal; lift needs a bound vortex along +y at the
  // leading edge, which the leading ring edge (walked along −y) carries only if G < 0.
  const SteadySolution sol = plate_solution(4.0);
  const Eigen::VectorXd G = sol.bound_circulation(0);
  EXPECT_LT(G.maxCoeff(), 0.0);
  // ΔCp = Cp_lower − Cp_upper > 0 everywhere on a flat plate at positive incidence, largest at
  // the leading edge (thin-aerofoil theory: ΔCp ∝ √((1−x)/x)).
  EXPECT_GT(sol.panel_loads.dcp.minCoeff(), 0.0);
  const int mid = 12;
  for (int i = 0; i + 1 < 6; ++i)
    EXPECT_GT(sol.panel_loads.dcp(i * 24 + mid), sol.panel_loads.dcp((i + 1) * 24 + mid)) << "row " << i;
  EXPECT_GT(sol.total.force.z(), 0.0);
}

TEST(Loads, PressureJumpForceMatchesKuttaJoukowskiOnBoundSegments) {
  // Independent route to the same force: F = ρ Σ Γ_e (V(mid_e) × l_e) over bound segments,
  // with V the total velocity at the segment midpoint (the segment's own kernel gives 0 on its
  // line). The pressure jump keeps only the normal part of this force, evaluated at the control
  // points (measured agreement here: 1e-5 relative); a sign, factor or weighting error in either
  // route is off by tens of per cent.
  const SteadySolution sol = plate_solution(4.0);
  const VortexSystem& sys = sol.system;
  Segments segs;
  sys.fill_segments(sol.G, {}, segs);
  Points mids(3, static_cast<Eigen::Index>(sys.segments.size()));
  for (size_t i = 0; i < sys.segments.size(); ++i)
    mids.col(static_cast<Eigen::Index>(i)) = 0.5 * (sys.nodes.col(sys.segments[i].a) + sys.nodes.col(sys.segments[i].b));
  DirectEvaluator eval(SegmentKernel{CoreModel::Singular, 2});
  Points v;
  eval.induced_velocity(segs, mids, v);
  Vec3 f = Vec3::Zero();
  for (size_t i = 0; i < sys.segments.size(); ++i) {
    const auto& s = sys.segments[i];
    if (!sys.is_bound(s.plus)) continue;
    const Vec3 l = sys.nodes.col(s.b) - sys.nodes.col(s.a);
    const Vec3 vel = Vec3(v.col(static_cast<Eigen::Index>(i))) + Vec3(1, 0, 0);
    f += segs.gamma[i] * vel.cross(l);
  }
  const Vec3 n(std::sin(4.0 * kPi / 180), 0, std::cos(4.0 * kPi / 180));
  std::printf("pressure-jump normal force %.6f, Kutta-Joukowski %.6f\n", sol.total.force.dot(n), f.dot(n));
  EXPECT_NEAR(sol.total.force.dot(n), f.dot(n), 1e-3 * std::abs(f.dot(n)));
}

TEST(Loads, UnsteadyTermAddsForceAlongTheNormalWhenTheRingCirculationFalls) {
  // p_L − p_U = ρ[(V_m − V_cp)·ΔV − ∂G/∂t]: with Φ_U − Φ_L = −G, a ring whose circulation
  // becomes more negative (building up lift) feels an extra push along +n of ρ A |∂G/∂t|.
  const SteadySolution sol = plate_solution(0.0, 2, 2);
  const int n = sol.system.num_bound_rings;
  const Points zero_v = Points::Zero(3, n);
  Eigen::VectorXd dG = Eigen::VectorXd::Constant(n, -2.0);
  ReferenceValues ref;
  ref.density = 1.5;
  Eigen::VectorXd areas(n);
  areas = sol.lattices[0].areas;
  const PanelLoads pl = pressure_jump_loads(sol.system, sol.G, sol.lattices[0].normals, areas,
                                            sol.lattices[0].control_points, zero_v, dG, ref);
  for (int i = 0; i < n; ++i) {
    EXPECT_NEAR(pl.force(2, i), 1.5 * 2.0 * areas(i), 1e-12);
    EXPECT_NEAR(pl.dcp(i), 2.0 * 2.0, 1e-12);  // ΔCp = −2 ∂G/∂t / V_ref² with V_ref = 1
  }
}

TEST(Loads, CoefficientsUseReferenceValues) {
  ForceMoment fm;
  fm.force = Vec3(1, 2, 3);
  fm.moment = Vec3(4, 5, 6);
  ReferenceValues ref;
  ref.density = 2.0;
  ref.velocity = 3.0;
  ref.area = 0.5;
  ref.length = 4.0;
  const Coefficients c = to_coefficients(fm, ref);
  const double qs = 0.5 * 2.0 * 9.0 * 0.5;
  EXPECT_NEAR(c.CF.y(), 2.0 / qs, 1e-15);
  EXPECT_NEAR(c.CM.z(), 6.0 / (qs * 4.0), 1e-15);
}

}  // namespace
}  // namespace fastwake
