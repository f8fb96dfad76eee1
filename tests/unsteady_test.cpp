// Time-marching UVLM (solvers/unsteady.hpp): shedding and Kelvin's theorem, the impulsively
// started wing against the steady solver (Katz & Plotkin set-up), influence-matrix reuse, and
// the convection schemes.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "core/generators.hpp"
#include "core/case.hpp"
#include "fmm/fmm.hpp"
#include "fmm/treecode.hpp"
#include "solvers/configuration.hpp"
#include "solvers/run.hpp"
#include "solvers/steady.hpp"
#include "solvers/unsteady.hpp"

namespace fastwake {
namespace {

// Katz & Plotkin (2001) §13.12: rectangular flat wing, A = 4, α = 5°, 4 × 13 panels.
FlatPlateParams kp_wing() {
  FlatPlateParams p;
  p.span = 4.0;
  p.chord = 1.0;
  p.alpha_deg = 5.0;
  p.chordwise_panels = 4;
  p.spanwise_panels = 13;
  p.spanwise_spacing = Spacing::Uniform;
  return p;
}

ReferenceValues wing_ref() {
  ReferenceValues ref;
  ref.area = 4.0;
  return ref;
}

double lift(const UnsteadySolver& u, const ReferenceValues& ref) {
  return to_coefficients(u.surface_load(0), ref).CF.z();  // V∞ along +x: lift is CFz
}

double steady_lift() {
  SteadyOptions so;
  so.kernel.model = CoreModel::Singular;
  so.wake_length = 400.0;
  const ReferenceValues ref = wing_ref();
  return to_coefficients(solve_steady({make_flat_plate(kp_wing(), "w", "w")}, Vec3(1, 0, 0), so, ref).total, ref).CF.z();
}

std::vector<double> impulsive_history(double dt, int steps, bool free_wake, Convection conv = Convection::Euler) {
  UnsteadyOptions o;
  o.kernel.model = CoreModel::Singular;
  o.dt = dt;
  o.free_wake = free_wake;
  o.convection = conv;
  const ReferenceValues ref = wing_ref();
  UnsteadySolver u({make_flat_plate(kp_wing(), "w", "w")}, {FrameChain{}}, Vec3(1, 0, 0), o, ref);
  u.initialize();
  std::vector<double> cl{lift(u, ref)};
  for (int n = 1; n <= steps; ++n) {
    u.advance();
    cl.push_back(lift(u, ref));
  }
  return cl;
}

TEST(Unsteady, ImpulsiveWingReachesTheSteadySolutionAfter60Chords) {
  // Prescribed wake (nodes move with V∞), U∞Δt/c = 1/4: with the wake frozen flat, the only
  // difference from the steady solver is time itself, so after 60 chords the lift must agree to
  // well within 1 % (the starting vortex 60 chords behind contributes ~1e-4).
  const double cs = steady_lift();
  const std::vector<double> cl = impulsive_history(0.25, 240, false);
  std::printf("steady CL %.5f, unsteady CL after 60 chords %.5f\n", cs, cl.back());
  EXPECT_NEAR(cl.back(), cs, 0.01 * cs);
  EXPECT_LT(cl.back(), cs) << "approached from below (Wagner)";
}

TEST(Unsteady, ImpulsiveWingLiftRisesMonotonicallyAfterTheAddedMassPeak) {
  // Katz & Plotkin set-up: U∞Δt/c = 1/16, free wake, 4 chords of travel.
  const std::vector<double> cl = impulsive_history(1.0 / 16, 64, true);
  const double cs = steady_lift();
  // The first step carries the ∂G/∂t added-mass spike (circulation appears from rest). Step 1
  // dips (the first wake row, shed with step 0's circulation, makes ∂G/∂t negative for one
  // step: an artefact of the explicit Kutta condition), step 2 is back near the peak, and the
  // added-mass part then decays while circulation builds up.
  EXPECT_GT(cl[0], 3.0 * cs);
  EXPECT_LT(cl[1], cl[2]);
  // After the added-mass transient (within the first chord of travel) the lift rises
  // monotonically towards the steady value (Wagner-like growth).
  size_t imin = 2;
  for (size_t i = 2; i < 32; ++i)
    if (cl[i] < cl[imin]) imin = i;
  std::printf("minimum CL %.5f at step %zu (t = %.3f c/U), CL(4c) = %.5f, steady %.5f\n", cl[imin], imin,
              imin / 16.0, cl.back(), cs);
  EXPECT_LE(imin, 16u);
  for (size_t i = imin; i + 1 < cl.size(); ++i) EXPECT_GT(cl[i + 1], cl[i]) << "step " << i;
  EXPECT_LT(cl.back(), cs);
  EXPECT_GT(cl.back(), 0.9 * cs);
}

TEST(Unsteady, ConvectionSchemesAgreeOnTheImpulsiveWing) {
  const std::vector<double> e = impulsive_history(1.0 / 8, 24, true, Convection::Euler);
  const std::vector<double> pc = impulsive_history(1.0 / 8, 24, true, Convection::PredictorCorrector);
  const std::vector<double> ab = impulsive_history(1.0 / 8, 24, true, Convection::AdamsBashforth2);
  EXPECT_NEAR(pc.back(), e.back(), 5e-3 * e.back());
  EXPECT_NEAR(ab.back(), e.back(), 5e-3 * e.back());
  EXPECT_NE(pc.back(), e.back()) << "the schemes are really different";
}

TEST(Unsteady, ShedRowsCarryThePreviousTrailingEdgeCirculationAndKelvinHolds) {
  UnsteadyOptions o;
  o.kernel.model = CoreModel::Vatistas;
  o.rc_bound = o.rc_wake = 0.01;
  o.dt = 0.1;
  const ReferenceValues ref = wing_ref();
  const Surface wing = make_flat_plate(kp_wing(), "w", "w");
  UnsteadySolver u({wing}, {FrameChain{}}, Vec3(1, 0, 0), o, ref);
  u.initialize();
  std::vector<Eigen::VectorXd> te_history;
  auto te = [&] {
    Eigen::VectorXd g(13);
    const Eigen::VectorXd G = u.bound_circulation(0);
    for (int k = 0; k < 13; ++k) g(k) = G(wing.trailing_edge_panels[static_cast<size_t>(k)]);
    return g;
  };
  te_history.push_back(te());
  for (int n = 1; n <= 8; ++n) {
    u.advance();
    te_history.push_back(te());
    const WakeStrip& w = u.wake(0);
    ASSERT_EQ(w.rows(), n);
    // Row r was shed at step n − r and took the trailing-edge circulation of step n − r − 1.
    for (int r = 0; r < n; ++r)
      for (int k = 0; k < 12 + 1; ++k)
        EXPECT_EQ(w.gamma(w.ring(r, k)), te_history[static_cast<size_t>(n - r - 1)](k)) << "row " << r;
  }
  // Kelvin: every ring is a closed loop, so the total vorticity Σ Γ_e l_e over all physical
  // segments (bound + wake) vanishes; a lost or doubled trailing-edge segment would not.
  auto total_vorticity = [](const VortexSystem& sys, const Eigen::VectorXd& G) {
    Vec3 s = Vec3::Zero();
    double scale = 0;
    for (const auto& e : sys.segments) {
      const double g = (e.plus >= 0 ? G(e.plus) : 0.0) - (e.minus >= 0 ? G(e.minus) : 0.0);
      const Vec3 l = sys.nodes.col(e.b) - sys.nodes.col(e.a);
      s += g * l;
      scale += std::abs(g) * l.norm();
    }
    return s.norm() / scale;
  };
  std::vector<Lattice> lats{u.lattice(0)};
  std::vector<WakeStrip> wakes{u.wake(0)};
  VortexSystem sys = build_vortex_system(lats, wakes);
  const Eigen::VectorXd G = gather_circulations(sys, {u.bound_circulation(0)}, wakes);
  EXPECT_LT(total_vorticity(sys, G), 1e-14);
  // Without the root vortex (thesis §5.2) vortex lines end in the fluid: the check sees it.
  wakes[0].dropped_column = 0;
  sys = build_vortex_system(lats, wakes);
  EXPECT_GT(total_vorticity(sys, gather_circulations(sys, {u.bound_circulation(0)}, wakes)), 1e-3);
}

// The Katz–Plotkin wing flying at kFlightSpeed along −x through still air (V_ref = 1), with the options `o`.
constexpr double kFlightSpeed = 1.0;
UnsteadySolver wing_flying_through_still_air(const UnsteadyOptions& o) {
  ReferenceValues ref = wing_ref();
  ref.velocity = kFlightSpeed;
  FrameMotion flight;
  flight.velocity = Vec3(-kFlightSpeed, 0, 0);
  return UnsteadySolver({make_flat_plate(kp_wing(), "w", "w")}, {FrameChain{{flight}}}, Vec3::Zero(), o, ref);
}

// The loads' bound-induced velocity sums VortexSystem::fill_bound_segments(): the system must list
// every segment with a bound ring on either side before every wake segment, and those alone must
// give the bound lattice's whole velocity (the wake's segments carry exactly zero then).
TEST(Unsteady, BoundSegmentsComeFirstAndCarryTheWholeBoundVelocity) {
  UnsteadyOptions o;
  o.dt = 0.1;
  o.free_wake = false;
  UnsteadySolver u = wing_flying_through_still_air(o);
  u.initialize();
  for (int n = 0; n < 5; ++n) u.advance();
  std::vector<Lattice> lats{u.lattice(0)};
  std::vector<WakeStrip> wakes{u.wake(0)};
  const VortexSystem sys = build_vortex_system(lats, wakes);
  const size_t bound = sys.segments.size() - static_cast<size_t>(sys.num_wake_segments);
  ASSERT_GT(sys.num_wake_segments, 0);
  for (size_t i = 0; i < sys.segments.size(); ++i) {
    const auto& e = sys.segments[i];
    EXPECT_EQ(sys.is_bound(e.plus) || sys.is_bound(e.minus), i < bound) << "segment " << i;
  }
  Eigen::VectorXd Gb = Eigen::VectorXd::Zero(sys.num_rings);
  Gb.head(sys.num_bound_rings) = u.bound_circulation(0);
  const CoreRadii cores{0.0, 0.0, 0.0, o.dt};
  Segments all, only;
  sys.fill_segments(Gb, cores, all);
  sys.fill_bound_segments(Gb, cores, only);
  ASSERT_EQ(only.size(), bound);
  Points u_all, u_only;
  const Points& x = lats[0].control_points;
  DirectEvaluator(SegmentKernel{CoreModel::Vatistas, 2}).induced_velocity(all, x, u_all);
  DirectEvaluator(SegmentKernel{CoreModel::Vatistas, 2}).induced_velocity(only, x, u_only);
  EXPECT_TRUE(u_all == u_only) << "largest difference " << (u_all - u_only).cwiseAbs().maxCoeff();
}

// Wake ages and core growth: a wing flying at −V through still air with a prescribed wake leaves
// every wake node where the trailing edge was when it was shed, so a wake segment's age in steps is its
// midpoint's distance behind the trailing edge over |V|·dt, found here from the geometry alone. The
// grown core radius follows sqrt(rc² + growth·age·dt); bound segments (the trailing edge included)
// keep their own radius.
TEST(Unsteady, WakeSegmentAgesFollowTheirDistanceBehindTheTrailingEdge) {
  UnsteadyOptions o;
  o.dt = 0.1;
  o.free_wake = false;
  o.rc_bound = 0.02;
  o.rc_wake = 0.01;
  o.core_growth = 0.004;
  UnsteadySolver u = wing_flying_through_still_air(o);
  u.initialize();
  const int steps = 6;
  for (int n = 0; n < steps; ++n) u.advance();
  std::vector<Lattice> lats{u.lattice(0)};
  std::vector<WakeStrip> wakes{u.wake(0)};
  const VortexSystem sys = build_vortex_system(lats, wakes);
  const double te_x = lats[0].nodes(0, lats[0].trailing_edge.front());
  const CoreRadii cores{o.rc_bound, o.rc_wake, o.core_growth, o.dt};
  Segments segs;
  sys.fill_segments(Eigen::VectorXd::Ones(sys.num_rings), cores, segs);
  int wake = 0;
  double oldest = 0;
  for (size_t i = 0; i < sys.segments.size(); ++i) {
    const auto& e = sys.segments[i];
    if (sys.is_bound(e.plus)) {
      EXPECT_EQ(segs.rc[i], o.rc_bound);
      continue;
    }
    ++wake;
    const double mid_x = 0.5 * (sys.nodes(0, e.a) + sys.nodes(0, e.b));
    const double age = (mid_x - te_x) / (kFlightSpeed * o.dt);
    EXPECT_NEAR(e.age, age, 1e-9) << "segment " << i;
    EXPECT_NEAR(segs.rc[i], std::sqrt(o.rc_wake * o.rc_wake + o.core_growth * age * o.dt), 1e-12);
    oldest = std::max(oldest, e.age);
  }
  EXPECT_EQ(wake, sys.num_wake_segments);
  EXPECT_EQ(oldest, steps);
}

TEST(Unsteady, RigidRotorFactorisesOnceTwoRotorsInRelativeMotionEveryStep) {
  RotorParams rp;
  rp.blades = 2;
  rp.chordwise_panels = 2;
  rp.spanwise_panels = 4;
  rp.collective_deg = 8.0;
  FrameMotion hub;
  hub.omega_body = Vec3(0, 0, 10.0);
  const double dt = 10.0 * kPi / 180.0 / 10.0;
  ReferenceValues ref;
  UnsteadyOptions o;
  o.dt = dt;
  o.rc_bound = o.rc_wake = 0.01;
  {
    std::vector<Surface> blades = make_rotor(rp, "r", "r");
    UnsteadySolver u(blades, {FrameChain{{hub}}, FrameChain{{hub}}}, Vec3::Zero(), o, ref);
    u.initialize();
    for (int n = 0; n < 5; ++n) u.advance();
    EXPECT_TRUE(u.rigid());
    EXPECT_EQ(u.factorizations(), 1);
  }
  {
    std::vector<Surface> a = make_rotor(rp, "a", "a"), b = make_rotor(rp, "b", "b");
    FrameMotion hub_b = hub;
    hub_b.origin = Vec3(3.0, 0, 0);
    hub_b.omega_body = Vec3(0, 0, -10.0);
    std::vector<Surface> all{a[0], a[1], b[0], b[1]};
    UnsteadySolver u(all, {FrameChain{{hub}}, FrameChain{{hub}}, FrameChain{{hub_b}}, FrameChain{{hub_b}}},
                     Vec3::Zero(), o, ref);
    u.initialize();
    for (int n = 0; n < 5; ++n) u.advance();
    EXPECT_FALSE(u.rigid());
    EXPECT_EQ(u.num_bodies(), 2);
    EXPECT_EQ(u.factorizations(), 6);
    // The block-wise update (only rotor-a ↔ rotor-b blocks recomputed) equals a full assembly
    // at the current positions.
    std::vector<Lattice> lats;
    std::vector<WakeStrip> wakes;
    for (size_t s = 0; s < 4; ++s) {
      lats.push_back(u.lattice(s));
      wakes.push_back(u.wake(s));
    }
    const VortexSystem sys = build_vortex_system(lats, wakes);
    const int nb = sys.num_bound_rings;
    std::vector<int> col(static_cast<size_t>(sys.num_rings), -1);
    for (int g = 0; g < nb; ++g) col[static_cast<size_t>(g)] = g;
    Points cps(3, nb), nrm(3, nb);
    for (size_t s = 0; s < 4; ++s) {
      cps.middleCols(sys.bound_offset[s], lats[s].num_rings()) = lats[s].control_points;
      nrm.middleCols(sys.bound_offset[s], lats[s].num_rings()) = lats[s].normals;
    }
    Eigen::MatrixXd full = Eigen::MatrixXd::Zero(nb, nb);
    assemble_influence(SegmentKernel{}, sys, col, cps, nrm, 0.01, 0.01, full);
    EXPECT_LT((full - u.influence_matrix()).cwiseAbs().maxCoeff(), 1e-12 * full.cwiseAbs().maxCoeff());
    // And the blocks between the rotors really changed since the start.
    EXPECT_GT((full.topRightCorner(nb / 2, nb / 2)).norm(), 0.0);
  }
}

TEST(Unsteady, ControlPointVelocityOfARotorIsOmegaCrossR) {
  // The boundary condition sees the blade's motion: with no wake yet and no free stream, the
  // solution cancels ω × r · n at every control point, and the rotor produces thrust along +z.
  RotorParams rp;
  rp.chordwise_panels = 3;
  rp.spanwise_panels = 6;
  FrameMotion hub;
  hub.omega_body = Vec3(0, 0, 20.0);
  UnsteadyOptions o;
  o.dt = 0.01;
  o.rc_bound = o.rc_wake = 0.005;
  ReferenceValues ref;
  UnsteadySolver u(make_rotor(rp, "r", "r"), {FrameChain{{hub}}, FrameChain{{hub}}}, Vec3::Zero(), o, ref);
  u.initialize();
  for (int n = 0; n < 6; ++n) u.advance();
  const Pose& p = u.pose(0);
  for (int i = 0; i < u.lattice(0).num_rings(); ++i) {
    const Vec3 x = u.lattice(0).control_points.col(i);
    const Vec3 expected = Vec3(0, 0, 20.0).cross(x);
    EXPECT_LT((p.point_velocity(x) - expected).norm(), 1e-12);
  }
  EXPECT_GT(u.surface_load(0).force.z() + u.surface_load(1).force.z(), 0.0);
}

// The two-blade rotor of the error-watch tests: 2 × 6 panels a blade, 20 rad/s, 10° a step, the
// treecode at 1e-6, the watch every 4 steps.
struct WatchedRotor {
  RotorParams rp;
  FrameMotion hub;
  UnsteadyOptions o;
  ReferenceValues ref;
  WatchedRotor() {
    rp.chordwise_panels = 2;
    rp.spanwise_panels = 6;
    hub.omega_body = Vec3(0, 0, 20.0);
    o.dt = 10.0 * kPi / 180.0 / 20.0;
    o.rc_bound = o.rc_wake = 0.005;
    o.evaluator = EvaluatorKind::Treecode;
    o.tree.tolerance = 1e-6;
    o.verify_every = 4;
  }
  std::vector<Surface> surfaces() const { return make_rotor(rp, "r", "r"); }
  std::vector<FrameChain> frames() const { return {FrameChain{{hub}}, FrameChain{{hub}}}; }
};

TEST(Unsteady, ErrorWatchMeasuresTheFastEvaluatorAgainstDirectSummation) {
  WatchedRotor w;
  UnsteadySolver u(w.surfaces(), w.frames(), Vec3::Zero(), w.o, w.ref);
  u.initialize();
  int measured = 0;
  for (int n = 1; n <= 40; ++n) {
    u.advance();
    if (n % 4 == 0) {
      ++measured;
      EXPECT_FALSE(std::isnan(u.last_verify_error())) << "step " << n;
      EXPECT_LT(u.last_verify_error(), 1e-6) << "step " << n;
    } else {
      EXPECT_TRUE(std::isnan(u.last_verify_error())) << "step " << n;
    }
  }
  EXPECT_EQ(u.verifications(), measured);
  EXPECT_GT(u.max_verify_error(), 0.0) << "the treecode is not exact: the watch sees a non-zero error";
  // The same run with direct summation: thrust agrees closely after 40 steps (a chaotic wake
  // amplifies per-evaluation differences only slowly this early).
  w.o.evaluator = EvaluatorKind::Direct;
  UnsteadySolver d(w.surfaces(), w.frames(), Vec3::Zero(), w.o, w.ref);
  d.initialize();
  for (int n = 1; n <= 40; ++n) d.advance();
  EXPECT_EQ(d.verifications(), 0);
  const double tz = u.surface_load(0).force.z() + u.surface_load(1).force.z();
  const double dz = d.surface_load(0).force.z() + d.surface_load(1).force.z();
  EXPECT_NEAR(tz, dz, 1e-5 * std::abs(dz));
}

// solver.fmm.wake_tolerance: the wake nodes get an evaluator of their own at the looser tolerance,
// the control and load points keep the tight one. The error watch (on wake nodes) sees the loose
// evaluator's error: above what 1e-6 gives (the previous test: below 1e-6), below its own 1e-2.
TEST(Unsteady, WakeToleranceSetsTheWakeNodesEvaluatorOnly) {
  WatchedRotor w;
  w.o.wake_tolerance = 1e-2;
  UnsteadySolver u(w.surfaces(), w.frames(), Vec3::Zero(), w.o, w.ref);
  const auto* surface = dynamic_cast<const TreecodeEvaluator*>(&u.evaluator());
  const auto* wake = dynamic_cast<const TreecodeEvaluator*>(&u.wake_evaluator());
  ASSERT_TRUE(surface && wake);
  ASSERT_NE(surface, wake);
  EXPECT_EQ(surface->parameters().order, treecode_parameters(TreecodeOptions{1e-6}).order);
  EXPECT_EQ(wake->parameters().order, treecode_parameters(TreecodeOptions{1e-2}).order);
  u.initialize();
  for (int n = 1; n <= 40; ++n) u.advance();
  EXPECT_EQ(u.verifications(), 10);
  EXPECT_GT(u.max_verify_error(), 1e-5) << "the wake nodes were not summed at the wake tolerance";
  EXPECT_LT(u.max_verify_error(), 1e-2);
  // The same tolerance twice: one evaluator.
  w.o.wake_tolerance = w.o.tree.tolerance;
  UnsteadySolver same(w.surfaces(), w.frames(), Vec3::Zero(), w.o, w.ref);
  EXPECT_EQ(&same.evaluator(), &same.wake_evaluator());
}

// Far-wake coarsening (WakeStrip::coarsen): rows that age past coarsen_after merge pairwise, once
// each; the merged ring takes the two rings' mean circulation, the node row between them goes, and
// every other node and ring stays as it was. The impulsively started wing's lift moves by little:
// the coarsened rows are its far wake.
TEST(Unsteady, CoarsenedWakeMergesAgedRowsPairwiseAndBarelyMovesTheLift) {
  WakeStrip w;
  Points te(3, 3);
  te << 0, 0, 0, 0, 1, 2, 0, 0, 0;
  w.start(te);
  for (int n = 1; n <= 6; ++n) {
    Points t = te;
    t.row(0).setConstant(-n);
    w.shed(t, Eigen::Vector2d(n, 10 * n));
  }
  const WakeStrip before = w;
  ASSERT_EQ(w.coarsen(3), 5);  // rows 0…5; 3 fine, then the two oldest (4 and 5) merge, row 3 waits
  EXPECT_EQ(w.coarsen(3), -1);
  EXPECT_EQ(w.rows(), 5);
  EXPECT_EQ(w.coarse_rows, 1);
  for (int k = 0; k < 2; ++k) {
    for (int r = 0; r < 4; ++r) EXPECT_EQ(w.gamma(w.ring(r, k)), before.gamma(before.ring(r, k)));
    EXPECT_EQ(w.gamma(w.ring(4, k)), 0.5 * (before.gamma(before.ring(4, k)) + before.gamma(before.ring(5, k))));
  }
  for (int k = 0; k < 3; ++k) {
    for (int r = 0; r <= 4; ++r) EXPECT_EQ(w.nodes.col(w.node(r, k)), before.nodes.col(before.node(r, k))) << r;
    EXPECT_EQ(w.nodes.col(w.node(5, k)), before.nodes.col(before.node(6, k)));
  }
  // One more row ages past the fine ones: rows 3 and 4 are two, but 4 is merged already.
  w.shed(te, Eigen::Vector2d(7, 70));
  EXPECT_EQ(w.coarsen(3), 4);
  EXPECT_EQ(w.coarse_rows, 2);
  EXPECT_EQ(w.rows(), 5);
  EXPECT_EQ(WakeStrip().coarsen(3), -1);
  EXPECT_EQ(w.coarsen(0), -1);

  // The wing, Adams–Bashforth 2 (its history follows the removed rows), 40 steps, rows older than 8 merged.
  auto run = [](int coarsen_after, WakeStrip* wake) {
    UnsteadyOptions o;
    o.kernel.model = CoreModel::Vatistas;
    o.rc_bound = o.rc_wake = 0.02;
    o.dt = 0.125;
    o.convection = Convection::AdamsBashforth2;
    o.coarsen_after = coarsen_after;
    const ReferenceValues ref = wing_ref();
    UnsteadySolver u({make_flat_plate(kp_wing(), "w", "w")}, {FrameChain{}}, Vec3(1, 0, 0), o, ref);
    u.initialize();
    for (int n = 1; n <= 40; ++n) u.advance();
    if (wake) *wake = u.wake(0);
    return lift(u, ref);
  };
  WakeStrip coarse, full;
  const double cl_full = run(0, &full), cl_coarse = run(8, &coarse);
  std::printf("coarsened wake: %d rows against %d, CL %.6f against %.6f\n", coarse.rows(), full.rows(), cl_coarse, cl_full);
  EXPECT_EQ(full.rows(), 40);
  EXPECT_EQ(coarse.rows(), 8 + 16);
  EXPECT_NEAR(cl_coarse, cl_full, 3e-4 * cl_full);  // measured 3e-5
  EXPECT_NE(cl_coarse, cl_full);
}

// The FMM's tolerance on a real free wake: the long-wake case (Caradonna–Tung rotor, Vatistas core
// of 0.5 % R) run for 8 revolutions, its wake nodes' velocities from every segment, with the
// stretched wake's segment_split = 1, against direct summation, at the default θ and order for
// 1e-3 and 1e-6 and at the case's wake settings (1e-2, θ = 0.8).
TEST(Unsteady, FmmMeetsItsToleranceOnARealRotorWake) {
  const CaseSpec c = read_case(std::filesystem::path(FASTWAKE_SOURCE_DIR) / "cases/caradonna-tung/long-wake.toml",
                               {"simulation.revolutions=8", "output.vtk=false", "solver.fmm.verify_every=0"});
  const Configuration cfg = build_configuration(c);
  const ReferenceValues ref = resolve_reference(c, cfg.surfaces);
  const UnsteadyOptions o = unsteady_options(c, resolve_time(c));
  UnsteadySolver u(cfg.surfaces, frame_chains(cfg), c.freestream, o, ref);
  u.initialize();
  for (int n = 0; n < 8 * 36; ++n) u.advance();
  std::vector<Lattice> lats;
  std::vector<WakeStrip> wakes;
  std::vector<Eigen::VectorXd> bound;
  for (size_t s = 0; s < u.num_surfaces(); ++s) {
    lats.push_back(u.lattice(s));
    wakes.push_back(u.wake(s));
    bound.push_back(u.bound_circulation(s));
  }
  const VortexSystem sys = build_vortex_system(lats, wakes);
  Segments segs;
  sys.fill_segments(gather_circulations(sys, bound, wakes), CoreRadii{o.rc_bound, o.rc_wake, 0.0, o.dt}, segs);
  Points x(3, u.wake_nodes());
  Eigen::Index col = 0;
  for (const WakeStrip& w : wakes) {
    x.middleCols(col, w.nodes.cols()) = w.nodes;
    col += w.nodes.cols();
  }
  ASSERT_EQ(col, x.cols());
  Points ref_u, got;
  DirectEvaluator(o.kernel).induced_velocity(segs, x, ref_u);
  struct Setting {
    double tolerance, theta;
  };
  for (const Setting& st : {Setting{1e-2, 0.8}, Setting{1e-3, 0.0}, Setting{1e-6, 0.0}}) {
    TreecodeOptions t;
    t.tolerance = st.tolerance;
    t.theta = st.theta;
    t.segment_split = 1;
    FmmEvaluator fmm(o.kernel, t);
    fmm.induced_velocity(segs, x, got);
    const double e = (got - ref_u).norm() / ref_u.norm();
    std::printf("real wake, %zu segments, %ld nodes: tolerance %.0e (theta %.2f, p = %d) -> relative L2 %.3e, %ld pieces added\n",
                segs.size(), static_cast<long>(x.cols()), st.tolerance, fmm.parameters().theta, fmm.parameters().order, e,
                fmm.last_stats().split_pieces);
    // At 1e-6 the cut pieces' core reach (500 rc) exceeds the split length: nothing is cut.
    EXPECT_EQ(fmm.last_stats().split_pieces > 0, st.tolerance > 1e-6);
    EXPECT_LT(e, st.tolerance);
  }
}

}  // namespace
}  // namespace fastwake
