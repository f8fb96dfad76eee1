// Kutta–Joukowski loads with leading-edge suction (core/loads.hpp, loads.force =
// "kutta-joukowski") against the pressure-normal loads, classical wing theory and the
// Trefftz-plane drag, and a hovering rotor's induced torque against momentum theory.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <sstream>
#include <cstdio>

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "core/case.hpp"
#include "core/generators.hpp"
#include "core/loads.hpp"
#include "solvers/coefficients.hpp"
#include "solvers/configuration.hpp"
#include "solvers/run.hpp"
#include "solvers/steady.hpp"
#include "solvers/trim.hpp"
#include "solvers/unsteady.hpp"
#include "tests/process.hpp"
#include "tests/scratch_case.hpp"

namespace fastwake {
namespace {

namespace fs = std::filesystem;
constexpr double kDeg = kPi / 180.0;

/// The Trefftz-plane drag coefficient of a steady one-wing solution: its trailing edge's nodes
/// and its trailing-edge strips' circulations.
double trefftz_cd(const SteadySolution& sol, const Vec3& vinf, const ReferenceValues& ref) {
  const Lattice& L = sol.lattices[0];
  Points te(3, static_cast<Eigen::Index>(L.trailing_edge.size()));
  for (size_t k = 0; k < L.trailing_edge.size(); ++k) te.col(static_cast<Eigen::Index>(k)) = L.nodes.col(L.trailing_edge[k]);
  Eigen::VectorXd g(static_cast<Eigen::Index>(sol.surfaces[0].trailing_edge_panels.size()));
  for (Eigen::Index j = 0; j < g.size(); ++j) g(j) = sol.G(sol.surfaces[0].trailing_edge_panels[static_cast<size_t>(j)]);
  return trefftz_drag({te}, {g}, vinf, ref.density) / (0.5 * ref.density * ref.area);
}

struct WingRun {
  double CL = 0, CD = 0, CDi_trefftz = 0;
};

/// A flat rectangular wing of aspect ratio A (chord 1), steady, flat wake 30 spans long.
WingRun wing(double A, double alpha_deg, ForceMethod force, int ns = 40, int nc = 4) {
  FlatPlateParams p;
  p.span = A;
  p.chord = 1.0;
  p.alpha_deg = alpha_deg;
  p.chordwise_panels = nc;
  p.spanwise_panels = ns;
  p.spanwise_spacing = Spacing::Cosine;
  ReferenceValues ref;
  ref.area = A;
  ref.length = 1.0;
  SteadyOptions opt;
  opt.kernel.model = CoreModel::Singular;
  opt.wake_length = 30.0 * A;
  opt.force = force;
  const Vec3 vinf(1, 0, 0);
  const SteadySolution sol = solve_steady({make_flat_plate(p, "w", "w")}, vinf, opt, ref);
  const AeroCoefficients c = wind_axes(to_coefficients(sol.total, ref), vinf);
  return {c.CL, c.CD, trefftz_cd(sol, vinf, ref)};
}

TEST(Forces, BothMethodsGiveTheSameLiftAtSmallAngles) {
  // At α = 2° the two differ in lift by O(α²) (the pressure jump's normal is tilted by α from
  // the lift direction, and it misses the suction's lift part).
  const WingRun p = wing(8, 2, ForceMethod::Pressure), k = wing(8, 2, ForceMethod::KuttaJoukowski);
  EXPECT_NEAR(k.CL, p.CL, 3e-3 * p.CL);
  // The pressure-normal drag of a planar wing is CL tan α; Kutta–Joukowski's is the induced drag.
  EXPECT_NEAR(p.CD, p.CL * std::tan(2 * kDeg), 1e-3 * p.CD);
  EXPECT_LT(k.CD, 0.3 * p.CD);
}

TEST(Forces, InducedDragOfARectangularWingHasASpanEfficiencyNearOne) {
  // CDi = CL² / (π A e): lifting-line theory gives a rectangular wing of aspect ratio 8 δ ≈ 0.05,
  // e = 1/(1 + δ) ≈ 0.95 (Anderson, Aircraft Performance and Design, fig. 2.39); a lifting-surface
  // (vortex-lattice) solution comes out closer to 1 (here 0.994), an elliptic wing gives 1, and
  // nothing can exceed 1. A force without suction (e = CL/(πA tan α) ≈ 0.18 here) or without the
  // induced velocity at the bound vortices (e → ∞) is far outside.
  const double A = 8;
  const WingRun k = wing(A, 4, ForceMethod::KuttaJoukowski);
  const double e = k.CL * k.CL / (kPi * A * k.CD);
  std::printf("A = 8, alpha = 4 deg: CL %.5f, CDi %.6f (Trefftz %.6f), e %.4f\n", k.CL, k.CD, k.CDi_trefftz, e);
  EXPECT_GT(e, 0.90);
  EXPECT_LT(e, 1.0);
  // The near-field drag equals the far-field (Trefftz-plane) drag of the same circulations.
  EXPECT_NEAR(k.CD, k.CDi_trefftz, 0.03 * k.CDi_trefftz);
  const double e_trefftz = k.CL * k.CL / (kPi * A * k.CDi_trefftz);
  EXPECT_GT(e_trefftz, 0.90);
  EXPECT_LT(e_trefftz, 1.0);
}

TEST(Forces, TaperedSweptWingMatchesAvl) {
  // The AVL comparison wing of VortexLattice.jl's test suite (test/runtests.jl, "simple wing",
  // run 1; AVL 3.35): span 15, leading edge from x = 0 at the root to 0.4 at the tips, chord 2.2
  // to 1.8, incidence 2°, α = 1°, one chordwise and 12 uniform spanwise panels per half wing,
  // S = 30, c = 2, moments about x = 0.5. AVL: CL 0.24324, CD (near field) 0.00243, CD (Trefftz)
  // 0.00245, Cm −0.02252. As there, the chord is divided by cos 2° so that its x-extent is AVL's.
  // Differences left: FastWake's wake trails along V∞ (AVL's along x) and its panels are pitched
  // (AVL tilts the normals of a flat geometry); both are O(α²).
  FlatPlateParams p;
  p.span = 15.0;
  p.chord = 2.2 / std::cos(2 * kDeg);
  p.taper_ratio = 1.8 / 2.2;
  p.sweep_deg = std::atan(0.4 / 7.5) / kDeg;
  p.alpha_deg = 2.0;
  p.chordwise_panels = 1;
  p.spanwise_panels = 24;
  p.spanwise_spacing = Spacing::Uniform;
  ReferenceValues ref;
  ref.area = 30.0;
  ref.length = 2.0;
  ref.point = Vec3(0.5, 0, 0);
  const Vec3 vinf(std::cos(1 * kDeg), 0, std::sin(1 * kDeg));
  for (ForceMethod force : {ForceMethod::Pressure, ForceMethod::KuttaJoukowski}) {
    SteadyOptions opt;
    opt.kernel.model = CoreModel::Singular;
    opt.wake_length = 30.0 * 15.0;
    opt.force = force;
    const SteadySolution sol = solve_steady({make_flat_plate(p, "w", "w")}, vinf, opt, ref);
    const AeroCoefficients c = wind_axes(to_coefficients(sol.total, ref), vinf);
    // Pitching moment in stability axes = body y for a symmetric wing.
    std::printf("%s: CL %.5f CD %.5f Cm %.5f\n", force == ForceMethod::Pressure ? "pressure" : "kutta-joukowski",
                c.CL, c.CD, c.body.CM.y());
    EXPECT_NEAR(c.CL, 0.24324, 0.005 * 0.24324);
    EXPECT_NEAR(c.body.CM.y(), -0.02252, 0.01 * 0.02252);
    if (force == ForceMethod::KuttaJoukowski) {
      EXPECT_NEAR(c.CL, 0.24324, 0.001 * 0.24324);
      EXPECT_NEAR(c.CD, 0.00243, 0.02 * 0.00243);
      const double cd_ff = trefftz_cd(sol, vinf, ref);
      std::printf("Trefftz CD %.5f\n", cd_ff);
      EXPECT_NEAR(cd_ff, 0.00245, 0.02 * 0.00245);
    } else {
      EXPECT_GT(c.CD, 4 * 0.00243);  // the pressure-normal drag is not an induced drag
    }
  }
}

/// CL of a steady flat-plate wing (chord 1, cosine spanwise spacing, wake 30 spans, singular kernel)
/// of `span` with `spanwise` strips; the rest from `p`.
double wing_cl(FlatPlateParams p, double span = 8.0, int spanwise = 24) {
  p.span = span;
  p.spanwise_panels = spanwise;
  p.spanwise_spacing = Spacing::Cosine;
  ReferenceValues ref;
  ref.area = span * p.chord;
  SteadyOptions opt;
  opt.kernel.model = CoreModel::Singular;
  opt.wake_length = 30.0 * span;
  const Vec3 vinf(1, 0, 0);
  return wind_axes(to_coefficients(solve_steady({make_flat_plate(p, "w", "w")}, vinf, opt, ref).total, ref), vinf).CL;
}

TEST(Camber, ANaca2412WingLiftsAtZeroIncidenceAsAFlatWingAtItsZeroLiftAngle) {
  // Thin-airfoil theory: a mean line z(x) lifts as a flat plate at −α_L0 with
  // α_L0 = −(1/π) ∫₀^π z'(x) (cos θ − 1) dθ, x = (1 − cos θ)/2 (−2.08° for NACA 2412). Lifting-line
  // theory keeps the shift for a wing of any aspect ratio; the lattice should too.
  MeanLine naca;
  naca.m = 0.02;
  naca.p = 0.4;
  double alpha_l0 = 0;
  const int n = 20000;
  for (int k = 0; k < n; ++k) {
    const double th = kPi * (k + 0.5) / n, x = 0.5 * (1 - std::cos(th)), h = 1e-7;
    const double slope = (naca.z(x + h) - naca.z(x - h)) / (2 * h);
    alpha_l0 -= slope * (std::cos(th) - 1) * (kPi / n) / kPi;
  }
  EXPECT_NEAR(alpha_l0 / kDeg, -2.08, 0.01);
  auto lift = [&](const MeanLine& camber, double alpha_deg, int nc) {
    FlatPlateParams p;
    p.chord = 1.0;
    p.alpha_deg = alpha_deg;
    p.camber = camber;
    p.chordwise_panels = nc;
    return wing_cl(p, 10.0, 30);
  };
  // The flat plate's lift is converged chordwise (the ¼–¾ lattice is exact in 2-D); the
  // cambered one converges at first order in the chordwise panels (the mean line's slope is
  // resolved panel by panel), and the linearised theory is good to O(m) of the camber itself.
  const double flat = lift(MeanLine{}, -alpha_l0 / kDeg, 12);
  const double c12 = lift(naca, 0.0, 12), c24 = lift(naca, 0.0, 24), c48 = lift(naca, 0.0, 48);
  const double order = std::log2((c24 - c12) / (c48 - c24)), extrapolated = c48 + (c48 - c24) / (std::pow(2.0, order) - 1);
  std::printf("NACA 2412 at 0 deg: CL %.5f %.5f %.5f (12/24/48 chordwise), order %.2f, extrapolated %.5f; flat plate at "
              "%.3f deg: CL %.5f\n", c12, c24, c48, order, extrapolated, -alpha_l0 / kDeg, flat);
  EXPECT_NEAR(order, 1.0, 0.2);
  EXPECT_NEAR(c48, flat, 0.01 * flat);
  EXPECT_NEAR(extrapolated, flat, 0.03 * flat);
}

TEST(WingPlanform, TablesGiveTheirChordTwistAndMeanLine) {
  // A two-point chord table is the linear taper, node for node.
  FlatPlateParams taper;
  taper.span = 8.0;
  taper.chord = 1.2;
  taper.taper_ratio = 0.4;
  taper.spanwise_panels = 12;
  FlatPlateParams table = taper;
  table.taper_ratio = 1.0;
  table.chord_table = {{0.0, 1.2}, {1.0, 0.48}};
  const Points a = make_flat_plate(taper, "a", "a").mesh.nodes, b = make_flat_plate(table, "b", "b").mesh.nodes;
  EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 1e-15);
  // A uniform twist τ about the quarter chords of an unswept wing is the wing pitched by α + τ,
  // moved: the same lift.
  FlatPlateParams twisted;
  twisted.chord = 1.0;
  twisted.chordwise_panels = 8;
  twisted.alpha_deg = 3.0;
  twisted.twist_table = {{0.0, 2.0}, {1.0, 2.0}};
  FlatPlateParams pitched;
  pitched.chord = 1.0;
  pitched.chordwise_panels = 8;
  pitched.alpha_deg = 5.0;
  EXPECT_NEAR(wing_cl(twisted), wing_cl(pitched), 1e-12);
  // Wash-out (tips 3° down) lifts less than the untwisted wing, by the tip sections' share.
  FlatPlateParams washout = pitched;
  washout.twist_table = {{0.0, 0.0}, {1.0, -3.0}};
  EXPECT_LT(wing_cl(washout), wing_cl(pitched) - 0.02);
  // A tabulated mean line of 201 points of the NACA 2412 line lifts as the NACA line.
  FlatPlateParams naca;
  naca.chord = 1.0;
  naca.camber.m = 0.02;
  naca.camber.p = 0.4;
  naca.chordwise_panels = 24;
  FlatPlateParams tab = naca;
  tab.camber.m = tab.camber.p = 0.0;
  for (int k = 0; k <= 200; ++k) tab.camber.table.emplace_back(k / 200.0, naca.camber.z(k / 200.0));
  const double cl_naca = wing_cl(naca), cl_tab = wing_cl(tab);
  EXPECT_NEAR(cl_tab, cl_naca, 2e-3 * cl_naca);
  EXPECT_NEAR(tab.camber.zero_lift_angle(), naca.camber.zero_lift_angle(), 1e-4);
}

TEST(Forces, TrefftzDragOfAnEllipticLoadingConvergesToTheLiftingLineValue) {
  // Γ(y) = Γ0 √(1 − (2y/b)²) on n cosine-spaced strips: D → π ρ Γ0² / 8 (lifting-line theory,
  // any span). Piecewise-constant strips converge at first order: the error halves with n.
  const double b = 6.0, g0 = 0.7, rho = 1.3, exact = kPi * rho * g0 * g0 / 8;
  auto drag = [&](int n) {
    Points te(3, n + 1);
    Eigen::VectorXd g(n);
    for (int k = 0; k <= n; ++k) te.col(k) = Vec3(1.0, -0.5 * b * std::cos(kPi * k / n), 0.0);
    for (int j = 0; j < n; ++j) {
      const double y = 0.5 * (te(1, j) + te(1, j + 1));
      g(j) = -g0 * std::sqrt(1 - 4 * y * y / (b * b));  // negative: lifting up (core/loads.hpp)
    }
    return trefftz_drag({te}, {g}, Vec3(1, 0, 0), rho);
  };
  const double d400 = drag(400), d800 = drag(800);
  EXPECT_NEAR(d400, exact, 4e-3 * exact);
  EXPECT_NEAR((exact - d400) / (exact - d800), 2.0, 0.1);
  EXPECT_NEAR(2 * d800 - d400, exact, 1e-4 * exact);  // Richardson
}

/// A scratch folder with a small hovering rotor case (2 blades, R = 1, Ω = 1, no precone, 3
/// revolutions) and, if given, a polar file next to it.
struct RotorCase : fastwake_test::ScratchCase {
  explicit RotorCase(const std::string& tag) : ScratchCase("forces_" + tag) {}
  RunReport run(const std::string& extra, const std::string& polar = "") const {
    if (!polar.empty()) write("polar.csv", polar);
    const fs::path file = write("r.toml", "[simulation]\ntype = \"unsteady\"\nrevolutions = 3\naverage_revolutions = 1\n"
                                          "[solver]\nevaluator = \"direct\"\nconvection = \"euler\"\ncore_radius = 0.01\n"
                                          "[output]\nvtk = false\n"
                                          "[[surface]]\nname = \"rotor\"\ngenerator = \"rotor\"\nblades = 2\nradius = 1.0\n"
                                          "chord = 0.1\nroot_cutout = 0.2\ncollective_deg = 8.0\nchordwise_panels = 3\n"
                                          "spanwise_panels = 8\nomega = 1.0\ndpsi_deg = 15.0\n" + extra);
    return ScratchCase::run(file, "out");
  }
};

TEST(Forces, ProfileTorqueOfAUniformDragBladeIsTheIntegralOfItsDrag) {
  // cd = 0.012 at every cl: Q = N ∫ ½ρ(Ωr)² c cd r dr from r0 to R, so
  // CQ_profile = N c cd (R⁴ − r0⁴) / (8πR⁵) (R = Ω = ρ = 1, N = 2, c = 0.1, r0 = 0.2).
  const RotorCase rc("uniform");
  const RunReport plain = rc.run("");
  const RunReport r = rc.run("section_polar = \"polar.csv\"\n", "alpha_deg,cl,cd\n-20,-2.2,0.012\n20,2.2,0.012\n");
  const GroupCoefficients &g = r.groups.at(0), &p = plain.groups.at(0);
  const double expected = 2 * 0.1 * 0.012 * (1 - std::pow(0.2, 4)) / (8 * kPi);
  EXPECT_NEAR(g.CQ_profile, expected, 1e-12 * expected);
  EXPECT_NEAR(g.CQ - p.CQ, expected, 1e-12 * expected);  // added to the torque
  EXPECT_EQ(g.CT, p.CT);                                  // and to nothing the lattice sees
  // A profile drag acts in the rotor plane against the motion: the blades' forces cancel, the
  // torque is about the hub axis only.
  EXPECT_LT((r.total.body.CF - plain.total.body.CF).norm(), 1e-12);
  // With tables over the Reynolds number Re = Ωr c/ν (here Re ≤ 0.1/ν): every strip below the
  // first table takes its cd, every strip above the last takes the last's.
  const std::string re_polar = "alpha_deg,cl,cd,re\n-20,-2.2,0.012,1e3\n20,2.2,0.012,1e3\n-20,-2.2,0.5,1e9\n20,2.2,0.5,1e9\n";
  const RunReport slow = rc.run("section_polar = \"polar.csv\"\n[freestream]\nkinematic_viscosity = 1e-3\n", re_polar);
  EXPECT_NEAR(slow.groups.at(0).CQ_profile, expected, 1e-12 * expected);
  const RunReport fast = rc.run("section_polar = \"polar.csv\"\n[freestream]\nkinematic_viscosity = 1e-12\n", re_polar);
  EXPECT_NEAR(fast.groups.at(0).CQ_profile, expected * 0.5 / 0.012, 1e-12 * expected);
}

TEST(Forces, ZeroDragPolarChangesNothingAndFigureOfMeritStaysBelowOne) {
  const RotorCase rc("zero");
  const RunReport plain = rc.run("[loads]\nforce = \"kutta-joukowski\"\n");
  const RunReport zero = rc.run("section_polar = \"polar.csv\"\n[loads]\nforce = \"kutta-joukowski\"\n",
                                "alpha_deg,cl,cd\n-10,-1.1,0\n10,1.1,0\n");
  EXPECT_EQ(zero.groups.at(0).CT, plain.groups.at(0).CT);
  EXPECT_EQ(zero.groups.at(0).CQ, plain.groups.at(0).CQ);
  // Momentum theory: CQ_induced = κ CT^1.5/√2 with κ ≥ 1, so the induced-only FM = 1/κ ≤ 1.
  const double fm = figure_of_merit(plain.groups_average.at(0));
  EXPECT_GT(fm, 0.6);
  EXPECT_LT(fm, 1.0);
}

TEST(Forces, HoveringRotorInducedTorqueIsMomentumTheoryTimesAnInducedPowerFactor) {
  // Caradonna–Tung rotor at 8° (cases/caradonna-tung/collective-8.toml on a coarser lattice, 5
  // revolutions): with Kutta–Joukowski loads the torque is the induced torque alone, and
  // CQ = κ CT^1.5/√2 with κ the induced-power factor, 1.1–1.3 for real rotors (Leishman,
  // Principles of Helicopter Aerodynamics, on momentum theory in hover). The pressure-normal torque carries the blade's
  // pitch (κ ≈ 2.3 on the case's own lattice: docs/theory.md, "Loads").
  const fs::path dir = fs::temp_directory_path() / ("fastwake_forces_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path file = dir / "rotor.toml";
  std::ofstream(file) << "[simulation]\ntype = \"unsteady\"\nrevolutions = 5\naverage_revolutions = 2\n"
                         "[freestream]\nvelocity = [0, 0, 0]\ndensity = 1.225\n"
                         "[solver]\nevaluator = \"direct\"\nconvection = \"euler\"\ncore_radius = 0.005715\n"
                         "[loads]\nforce = \"kutta-joukowski\"\n[output]\nvtk = false\n"
                         "[[surface]]\nname = \"rotor\"\ngenerator = \"rotor\"\nblades = 2\nradius = 1.143\n"
                         "aspect_ratio = 6.0\nroot_cutout = 0.2\ncollective_deg = 8.0\nprecone_deg = 0.5\n"
                         "chordwise_panels = 4\nspanwise_panels = 10\nrpm = 1250.0\ndpsi_deg = 10.0\n";
  RunOptions o;
  o.out_dir = dir / "out";
  o.quiet = true;
  const RunReport r = run_case(read_case(file), o);
  std::error_code ec;
  fs::remove_all(dir, ec);
  const GroupCoefficients& g = r.groups_average.at(0);
  const double kappa = g.CQ / (std::pow(g.CT, 1.5) / std::sqrt(2.0));
  std::printf("CT %.6f, CQ %.7f, kappa %.3f\n", g.CT, g.CQ, kappa);
  EXPECT_NEAR(g.CT, 0.0047, 0.0005);  // the case's thrust (measured 0.00459, NASA TM-81232)
  EXPECT_GT(kappa, 1.05);
  EXPECT_LT(kappa, 1.4);
}

TEST(Trim, MovesTheCollectiveUntilTheAveragedThrustIsOnTarget) {
  // The Caradonna–Tung rotor (coarse, 3 revolutions) gives CT ≈ 0.00466 at 8°; asked for
  // CT = 0.0042 the trim lowers the collective and stops within its tolerance. With one
  // revolution averaged, this coarse wake's CT scatters by ±1.3 % between collectives 0.03° apart
  // (measured: 0.004506 … 0.004630 at 7.834° … 7.866°), so the trim is asked for 2 %: the default
  // 0.5 % is below this case's scatter and would be met by chance only.
  const RotorCase rc("trim");
  const fs::path file = rc.dir / "t.toml";
  std::ofstream(file) << "[simulation]\ntype = \"unsteady\"\nrevolutions = 3\naverage_revolutions = 1\n"
                         "[freestream]\ndensity = 1.225\n[solver]\nevaluator = \"direct\"\nconvection = \"euler\"\n"
                         "core_radius = 0.005715\n[trim]\ntarget_ct = 0.0042\ntolerance = 0.02\n[output]\nvtk = false\n"
                         "[[surface]]\nname = \"rotor\"\ngenerator = \"rotor\"\nblades = 2\nradius = 1.143\n"
                         "aspect_ratio = 6.0\ncollective_deg = 8.0\nprecone_deg = 0.5\nchordwise_panels = 4\n"
                         "spanwise_panels = 10\nrpm = 1250.0\n";
  RunOptions o;
  o.out_dir = rc.dir / "out";
  o.quiet = true;
  const TrimResult t = run_trimmed(file, {}, o);
  ASSERT_TRUE(t.converged);
  ASSERT_GE(t.iterations.size(), 2u);
  EXPECT_GT(std::abs(t.iterations.front().ct - 0.0042), 0.05 * 0.0042);  // the start is off target
  EXPECT_NEAR(t.report.groups_average.at(0).CT, 0.0042, 0.02 * 0.0042);
  EXPECT_LT(t.spec.surfaces[0].rotor.params.collective_deg, 8.0);
  EXPECT_EQ(t.iterations.back().collective_deg, t.spec.surfaces[0].rotor.params.collective_deg);
  EXPECT_TRUE(fs::exists(o.out_dir / "trim.json"));
}

}  // namespace
}  // namespace fastwake

namespace fastwake {
namespace {

TEST(ForwardFlight, AdvanceRatioClimbRatioAndTheAdvancingSidesLift) {
  // The hovering rotor of RotorCase (R = Ω = 1) in a free stream: −0.1 x̂ is flight along +x at
  // μ = 0.1. A ccw rotor (ω along +z) advances on its −y side, which lifts more: the rolling moment
  // about x, Σ y F_z, is negative; a cw rotor's is positive. A climb (air from above, λ_c > 0)
  // lowers the blades' angle of attack, and the thrust.
  const RotorCase rc("flight");
  const RunReport hover = rc.run("");
  const RunReport ccw = rc.run("[freestream]\nvelocity = [-0.1, 0.0, 0.0]\n");
  {
    // azimuthal.csv: the strips at every step of the window with the blade's azimuth (ψ = 0 at the
    // tail, 90° advancing), and a blade moves on by dψ = 15° per step. Without cyclic pitch the
    // advancing half lifts more than the retreating half (the rolling moment above), and the front
    // of the disc more than the rear, where the skewed wake's inflow is larger (Glauert's
    // longitudinal inflow gradient, Leishman, Principles of Helicopter Aerodynamics, §3.4.3: λ grows
    // towards the rear, k_x > 0).
    std::ifstream in(rc.dir / "out" / "azimuthal.csv");
    std::string line;
    std::getline(in, line);
    EXPECT_EQ(line, "surface,step,psi_deg,r_over_R,cl,dCT_dr");
    double advancing = 0, retreating = 0, front = 0, rear = 0;
    int na = 0, nr = 0, nf = 0, nb = 0;
    std::map<int, double> psi_of_step;
    while (std::getline(in, line)) {
      std::stringstream ss(line);
      std::string surface, f;
      std::getline(ss, surface, ',');
      std::vector<double> v;
      while (std::getline(ss, f, ',')) v.push_back(std::stod(f));
      if (surface == "rotor.blade0") psi_of_step[static_cast<int>(v[0])] = v[1];
      if (v[2] < 0.5) continue;
      if (v[1] > 0 && v[1] < 180) advancing += v[4], ++na;
      if (v[1] > 180 && v[1] < 360) retreating += v[4], ++nr;
      if (v[1] > 90 && v[1] < 270) front += v[4], ++nf;
      if (v[1] < 90 || v[1] > 270) rear += v[4], ++nb;
    }
    ASSERT_GT(na * nr * nf * nb, 0);
    EXPECT_GT(advancing / na, retreating / nr);
    EXPECT_GT(front / nf, 1.2 * rear / nb);
    ASSERT_GE(psi_of_step.size(), 2u);
    const double dpsi = std::fmod(std::next(psi_of_step.begin())->second - psi_of_step.begin()->second + 360.0, 360.0);
    EXPECT_NEAR(dpsi, 15.0, 1e-9);
  }
  const RunReport cw = rc.run("rotation = \"cw\"\n[freestream]\nvelocity = [-0.1, 0.0, 0.0]\n");
  const RunReport climb = rc.run("[freestream]\nvelocity = [0.0, 0.0, -0.05]\n");
  EXPECT_NEAR(ccw.groups.at(0).mu, 0.1, 1e-12);
  EXPECT_NEAR(ccw.groups.at(0).lambda_c, 0.0, 1e-12);
  EXPECT_NEAR(climb.groups.at(0).lambda_c, 0.05, 1e-12);
  // The shaft tilted forward by 10° (hub_orientation_deg's rotation about y): the free stream
  // splits into μ = 0.1 cos 10° in the disc and λ_c = 0.1 sin 10° through it, from above.
  const RunReport tilted = rc.run("hub_orientation_deg = [0.0, 0.0, 10.0]\n[freestream]\nvelocity = [-0.1, 0.0, 0.0]\n");
  EXPECT_NEAR(tilted.groups.at(0).mu, 0.1 * std::cos(10 * kDeg), 1e-12);
  EXPECT_NEAR(tilted.groups.at(0).lambda_c, 0.1 * std::sin(10 * kDeg), 1e-12);
  EXPECT_NEAR(climb.groups.at(0).mu, 0.0, 1e-12);
  EXPECT_LT(ccw.total_average.body.CM.x(), 0.0);
  EXPECT_GT(cw.total_average.body.CM.x(), 0.0);
  EXPECT_NEAR(cw.total_average.body.CM.x(), -ccw.total_average.body.CM.x(), 0.05 * std::abs(ccw.total_average.body.CM.x()));
  EXPECT_GT(ccw.groups_average.at(0).CT, hover.groups_average.at(0).CT);  // translational lift
  EXPECT_LT(climb.groups_average.at(0).CT, hover.groups_average.at(0).CT);
}

}  // namespace
}  // namespace fastwake

namespace fastwake {
namespace {

TEST(Trim, NextCollectiveNeverRepeatsARunWhenTheThrustIsNotMonotonic) {
  // The runs of a rotor 0.5 R above the ground trimmed to CT = 0.00459: the free wake's CT
  // scatters by a few per cent, so 6.232° lifts more than 6.276°. Interpolating between the nearest
  // runs below and above in CT (6.218°, 6.276°) gave 6.232° again, and the trim repeated it until
  // its iterations ran out. The pairs adjacent in collective that straddle the target are
  // (6.218°, 6.232°) and (6.232°, 6.276°) on the far side; the rule takes the first, nearest in CT.
  const double target = 0.00459;
  std::vector<TrimIteration> runs{{8.0, 0.006605, 0}, {6.276, 0.00474, 0}, {6.138, 0.004383, 0}, {6.218, 0.004544, 0},
                                  {6.232, 0.004788, 0}};
  const double next = next_collective(runs, target);
  for (const auto& r : runs) EXPECT_GT(std::abs(next - r.collective_deg), 1e-3) << next;
  EXPECT_GT(next, 6.218);
  EXPECT_LT(next, 6.232);
  // One run: CT ∝ θ^1.5 (8° at CT 0.00478 → CT 0.00459 needs 8 (0.00459/0.00478)^(2/3) = 7.787°).
  EXPECT_NEAR(next_collective({{8.0, 0.00478, 0}}, target), 8.0 * std::pow(0.00459 / 0.00478, 1 / 1.5), 1e-12);
  // Two runs straddling the target closer than 2e-3°: nothing left to trim at this scatter.
  EXPECT_TRUE(std::isnan(next_collective({{6.2310, 0.0045, 0}, {6.2315, 0.0047, 0}}, target)));
  // All below: the secant, at most 3° from the nearest run.
  EXPECT_NEAR(next_collective({{4.0, 0.002, 0}, {5.0, 0.0025, 0}}, target), 8.0, 1e-12);
}

}  // namespace
}  // namespace fastwake

namespace fastwake {
namespace {

TEST(ForwardFlight, AdvanceAndClimbRatiosSetTheFreeStreamFromTheTipSpeed) {
  // freestream.advance_ratio and climb_ratio: V∞ = −ΩR (μ, 0, λ_c) of the first rotor, here
  // R = 1.5 and 600 rpm (ΩR = 20π), read back from the run as the disc's μ and λ_c.
  const fastwake_test::ScratchCase sc("forces_ratios");
  const std::string rotor =
      "[[surface]]\nname = \"rotor\"\ngenerator = \"rotor\"\nblades = 2\nradius = 1.5\nchord = 0.15\n"
      "collective_deg = 8.0\nchordwise_panels = 2\nspanwise_panels = 4\nrpm = 600.0\ndpsi_deg = 30.0\n";
  const std::string head = "[simulation]\ntype = \"unsteady\"\nrevolutions = 1\n[output]\nvtk = false\n[freestream]\n";
  const fs::path file = sc.write("r.toml", head + "advance_ratio = 0.2\nclimb_ratio = -0.02\n" + rotor);
  const CaseSpec c = read_case(file);
  const double tip = 600.0 * 2 * kPi / 60 * 1.5;
  EXPECT_NEAR(c.freestream.x(), -0.2 * tip, 1e-12 * tip);
  EXPECT_EQ(c.freestream.y(), 0.0);
  EXPECT_NEAR(c.freestream.z(), 0.02 * tip, 1e-12 * tip);
  const RunReport r = sc.run(file, "out");
  EXPECT_NEAR(r.groups.at(0).mu, 0.2, 1e-12);
  EXPECT_NEAR(r.groups.at(0).lambda_c, -0.02, 1e-12);
  // Bad inputs: a ratio to a tip speed without a rotor, and a velocity given as well.
  auto error_of = [&](const std::string& text) -> std::string {
    try {
      read_case(sc.write("bad.toml", text));
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  const std::string wing = "[[surface]]\nname = \"w\"\nspan = 4.0\nchord = 1.0\n";
  std::string m = error_of("[freestream]\nadvance_ratio = 0.1\n" + wing);
  EXPECT_NE(m.find("bad.toml:2: key 'freestream.advance_ratio': a ratio to a rotor's tip speed, but the case has no rotor"),
            std::string::npos) << m;
  m = error_of(head + "velocity = [-1.0, 0.0, 0.0]\nclimb_ratio = 0.1\n" + rotor);
  EXPECT_NE(m.find("bad.toml:8: key 'freestream.climb_ratio': give either velocity or"), std::string::npos) << m;
}

TEST(ForwardFlight, WakeRowsFartherThanMaxDistanceAreDropped) {
  // The rotor at μ = 0.1 with wake.max_distance = D: the wake keeps only the rows that reach
  // within D of the blade's trailing edge (its nodes' centroid, at 0.6 R), while without the key
  // every row shed is kept (72 steps: 72 rows per blade). A smaller D keeps fewer rows.
  const RotorCase rc("distance");
  const std::string flight = "[freestream]\nvelocity = [-0.1, 0.0, 0.0]\n[wake]\nmax_distance = 1.0\n";
  std::ofstream(rc.dir / "r.toml") << "[simulation]\ntype = \"unsteady\"\nrevolutions = 3\n"
                                      "[solver]\nevaluator = \"direct\"\nconvection = \"euler\"\ncore_radius = 0.01\n"
                                      "[[surface]]\nname = \"rotor\"\ngenerator = \"rotor\"\nblades = 2\nradius = 1.0\n"
                                      "chord = 0.1\nroot_cutout = 0.2\ncollective_deg = 8.0\nchordwise_panels = 3\n"
                                      "spanwise_panels = 8\nomega = 1.0\ndpsi_deg = 15.0\n"
                                   << flight;
  auto rows_kept = [&](double distance) {
    const CaseSpec c = read_case(rc.dir / "r.toml", {"wake.max_distance=" + std::to_string(distance)});
    const Configuration cfg = build_configuration(c);
    const TimeSettings ts = resolve_time(c);
    UnsteadySolver solver(cfg.surfaces, frame_chains(cfg), c.freestream, unsteady_options(c, ts, &cfg),
                          resolve_reference(c, cfg.surfaces));
    solver.initialize();
    for (int n = 0; n < ts.steps; ++n) solver.advance();
    int rows = 0;
    for (size_t s = 0; s < solver.num_surfaces(); ++s) {
      const WakeStrip& w = solver.wake(s);
      rows += w.rows();
      // The oldest kept node row reaches within D of the trailing edge (which moved on by one
      // step, 0.26 R at the tip, since the truncation).
      const Lattice& L = solver.lattice(s);
      Vec3 te = Vec3::Zero();
      for (int k : L.trailing_edge) te += L.nodes.col(k);
      te /= static_cast<double>(L.trailing_edge.size());
      double nearest = INFINITY;
      for (int k = 0; k < w.width; ++k) nearest = std::min(nearest, (Vec3(w.nodes.col(w.rows() * w.width + k)) - te).norm());
      if (distance > 0) {
        EXPECT_LE(nearest, distance + 0.3);
      }
    }
    return rows;
  };
  const int all = rows_kept(0.0), far = rows_kept(1.0), near = rows_kept(0.7);
  EXPECT_EQ(all, 2 * 72);
  EXPECT_LT(far, all);
  EXPECT_LT(near, far);
}

}  // namespace
}  // namespace fastwake

namespace fastwake {
namespace {

TEST(Probes, AveragedOverTheWindowOrTakenAtTheLastStep) {
  // output.probes_average: probes.csv holds the mean over the averaging window's steps. A steady
  // case has one state, so the mean is the final value, bit for bit; over the last revolution of a
  // hovering rotor the downwash 0.1 R below the disc at 0.7 R is negative (the air goes down through
  // the disc) and differs from the last step's.
  const fastwake_test::ScratchCase sc("probes");
  const std::string probes = "[output.probes]\ntype = \"circle\"\ncenter = [0.0, 0.0, -0.1]\nradius = 0.7\npoints = 12\n";
  auto w_of = [&](const std::string& text, const std::vector<std::string>& sets) {
    sc.run(sc.write("c.toml", text), "out", sets);
    const std::vector<std::string> rows = fastwake_test::lines(fastwake_test::slurp(sc.dir / "out" / "probes.csv"));
    std::vector<double> w;
    for (size_t i = 1; i < rows.size(); ++i) w.push_back(std::stod(fastwake_test::split(rows[i]).at(5)));
    return w;
  };
  const std::string wing = "[simulation]\ntype = \"steady\"\n[freestream]\nvelocity = [1.0, 0.0, 0.0]\n" + probes +
                           "[[surface]]\nname = \"w\"\nspan = 4.0\nchord = 1.0\nalpha_deg = 5.0\n";
  EXPECT_EQ(w_of(wing, {"output.vtk=false"}), w_of(wing, {"output.vtk=false", "output.probes_average=true"}));
  const std::string rotor =
      "[simulation]\ntype = \"unsteady\"\nrevolutions = 3\naverage_revolutions = 1\n"
      "[solver]\nevaluator = \"direct\"\nconvection = \"euler\"\ncore_radius = 0.01\n" + probes +
      "[[surface]]\nname = \"rotor\"\ngenerator = \"rotor\"\nblades = 2\nradius = 1.0\nchord = 0.1\n"
      "root_cutout = 0.2\ncollective_deg = 8.0\nchordwise_panels = 3\nspanwise_panels = 8\nomega = 1.0\ndpsi_deg = 15.0\n";
  const std::vector<double> last = w_of(rotor, {"output.vtk=false"});
  const std::vector<double> mean = w_of(rotor, {"output.vtk=false", "output.probes_average=true"});
  ASSERT_EQ(mean.size(), 12u);
  for (double w : mean) EXPECT_LT(w, 0.0);
  EXPECT_NE(mean, last);
}

}  // namespace
}  // namespace fastwake
