// Image planes (core/vortex_system.hpp, ImagePlane): a ground under a wing or rotor and a symmetry
// plane, against the configurations they stand for: the wing and its explicit mirror image, the
// whole wing, direct summation; and their input errors.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

#include <nlohmann/json.hpp>

#include "core/case.hpp"
#include "core/generators.hpp"
#include "fmm/evaluator.hpp"
#include "solvers/coefficients.hpp"
#include "solvers/configuration.hpp"
#include "solvers/run.hpp"
#include "solvers/steady.hpp"
#include "solvers/unsteady.hpp"
#include "tests/scratch_case.hpp"

namespace fastwake {
namespace {

namespace fs = std::filesystem;

SteadyOptions options() {
  SteadyOptions opt;
  opt.kernel.model = CoreModel::Singular;
  opt.wake_length = 240.0;
  return opt;
}

FlatPlateParams plate(double span, int spanwise) {
  FlatPlateParams p;
  p.span = span;
  p.chord = 1.0;
  p.alpha_deg = 5.0;
  p.chordwise_panels = 4;
  p.spanwise_panels = spanwise;
  p.spanwise_spacing = Spacing::Uniform;
  return p;
}

TEST(ImagePlane, ASegmentAndItsImageInduceNoFlowThroughThePlane) {
  // The solved wing over the ground z = −0.4 and its images: at points of the plane the normal
  // velocity vanishes (to rounding), while the wing alone induces a normal velocity there.
  ImagePlane ground;
  ground.point = Vec3(0, 0, -0.4);
  SteadyOptions opt = options();
  opt.images.planes = {ground};
  ReferenceValues ref;
  ref.area = 8;
  const SteadySolution sol = solve_steady({make_flat_plate(plate(8, 16), "w", "w")}, Vec3(1, 0, 0), opt, ref);
  Segments with, without;
  sol.system.fill_segments(sol.G, {0, 0}, with);
  VortexSystem alone = sol.system;
  alone.images.planes.clear();
  alone.fill_segments(sol.G, {0, 0}, without);
  ASSERT_EQ(with.size(), 2 * without.size());
  Points x(3, 50);
  for (int k = 0; k < 50; ++k) x.col(k) = Vec3(-2.0 + 0.13 * k, -3.0 + 0.11 * k, -0.4);
  DirectEvaluator direct;
  Points u, u0;
  direct.induced_velocity(with, x, u);
  direct.induced_velocity(without, x, u0);
  EXPECT_LT(u.row(2).cwiseAbs().maxCoeff(), 1e-14 * u0.row(2).cwiseAbs().maxCoeff() + 1e-15);
  EXPECT_GT(u0.row(2).cwiseAbs().maxCoeff(), 1e-3);
}

TEST(ImagePlane, AWingOverTheGroundIsTheWingBesideItsMirrorImage) {
  // The explicit image: the same plate with its nodes reflected in z = h (its rings walk the other
  // way round, so its circulations come out as −G). Both systems must give the wing the same
  // circulations and lift, to rounding; and the ground raises the lift (ground effect).
  const double h = -0.5;
  ImagePlane ground;
  ground.point = Vec3(0, 0, h);
  SteadyOptions opt = options();
  ReferenceValues ref;
  ref.area = 8;
  const Surface wing = make_flat_plate(plate(8, 16), "w", "w");
  Surface image = wing;
  image.name = image.group = "image";
  for (Eigen::Index k = 0; k < image.mesh.nodes.cols(); ++k) image.mesh.nodes.col(k) = ground.reflect(image.mesh.nodes.col(k));
  const SteadySolution pair = solve_steady({wing, image}, Vec3(1, 0, 0), opt, ref);
  const SteadySolution free = solve_steady({wing}, Vec3(1, 0, 0), opt, ref);
  opt.images.planes = {ground};
  const SteadySolution over = solve_steady({wing}, Vec3(1, 0, 0), opt, ref);
  const Eigen::Index n = wing.mesh.panels.cols();
  ASSERT_EQ(over.system.num_bound_rings, n);
  EXPECT_LT((over.bound_circulation(0) - pair.bound_circulation(0)).cwiseAbs().maxCoeff(),
            1e-10 * pair.bound_circulation(0).cwiseAbs().maxCoeff());
  EXPECT_LT((pair.bound_circulation(1) + pair.bound_circulation(0)).cwiseAbs().maxCoeff(),
            1e-10 * pair.bound_circulation(0).cwiseAbs().maxCoeff());
  const double lift_over = over.surface_loads[0].force.z(), lift_pair = pair.surface_loads[0].force.z();
  EXPECT_NEAR(lift_over, lift_pair, 1e-10 * lift_pair);
  std::printf("wing at h/c = 0.5 over the ground: lift %.6f against %.6f out of ground effect\n", lift_over,
              free.surface_loads[0].force.z());
  EXPECT_GT(lift_over, 1.1 * free.surface_loads[0].force.z());
}

TEST(ImagePlane, APanelledGroundGivesTheImagePlanesGroundEffect) {
  // cases/ground-effect: the AR-4 wing at h/c = 0.5 over the image plane, and over a panelled
  // ground instead (ground-box.obj, a closed box 0.05 thick with 0.2-chord cells under the wing;
  // docs/ground-effect.md has the refinement). The two model the same flow in different ways, so
  // the panelled wing's lift must carry the images' ground effect: measured 0.6 % off the increment
  // over free flight (CL 0.4090 against 0.4085, free 0.3220); a ground image with the wrong
  // circulation sign or at the wrong height misses by far more than the 3 % allowed.
  const fastwake_test::ScratchCase sc("images_panelled");
  const fs::path folder = fs::path(FASTWAKE_SOURCE_DIR) / "cases/ground-effect";
  const std::vector<std::string> quiet{"output.vtk=false"};
  const double images = sc.run(folder / "wing-ground.toml", "images", quiet).total.CL;
  std::vector<std::string> far = quiet;
  far.push_back("ground.height=-1e4");
  const double free = sc.run(folder / "wing-ground.toml", "free", far).total.CL;
  const RunReport panelled = sc.run(folder / "wing-panelled.toml", "panelled");
  ASSERT_EQ(panelled.groups.size(), 2u);
  ASSERT_EQ(panelled.groups[0].name, "wing");
  const double wing = panelled.groups[0].c.CL;
  EXPECT_GT(images - free, 0.2 * free);  // a strong ground effect: +27 %
  EXPECT_LT(std::abs(wing - images), 0.03 * (images - free)) << "panelled " << wing << ", images " << images;
}

TEST(ImagePlane, AHalfWingOnItsSymmetryPlaneIsTheWholeWing) {
  // Half the span (y from 0 to 4, 12 uniform strips) on the plane y = 0 against the whole wing
  // (y from −4 to 4, 24 strips, the same nodes on y ≥ 0): half the unknowns, the same lift.
  const fastwake_test::ScratchCase sc("images_half");
  const std::string head =
      "[simulation]\ntype = \"steady\"\n[freestream]\nvelocity = [10.0, 0.0, 0.0]\n[reference]\narea = 8.0\n"
      "point = [0.25, 0.0, 0.0]\n[output]\nvtk = false\n[solver]\ncore_model = \"none\"\n[wake]\nlength = 240.0\n";
  const fs::path whole_file = sc.write("whole.toml", head + "[[surface]]\nname = \"w\"\nspan = 8.0\nchord = 1.0\nalpha_deg = 5.0\n"
                                               "spanwise_panels = 24\nspanwise_spacing = \"uniform\"\n");
  const fs::path half_file = sc.write("half.toml", head + "[symmetry]\nplane = \"xz\"\n[[surface]]\nname = \"w\"\nspan = 4.0\nchord = 1.0\n"
                                              "alpha_deg = 5.0\nspanwise_panels = 12\nspanwise_spacing = \"uniform\"\n"
                                              "origin = [0.0, 2.0, 0.0]\n");
  const RunReport whole = sc.run(whole_file, "whole"), half = sc.run(half_file, "half");
  EXPECT_EQ(2 * half.bound_panels, whole.bound_panels);
  EXPECT_NEAR(half.total.CL, whole.total.CL, 1e-10 * whole.total.CL);
  EXPECT_NEAR(half.total.CD, whole.total.CD, 1e-9 * whole.total.CD);
  EXPECT_NEAR(half.total.body.CM.y(), whole.total.body.CM.y(), 1e-9 * std::abs(whole.total.body.CM.y()));
  EXPECT_NEAR(half.total.body.CM.x(), 0.0, 1e-12);  // the halves' rolling moments cancel
  EXPECT_NEAR(half.groups.at(0).c.CL, whole.total.CL, 1e-10 * whole.total.CL);  // the wing group is the whole wing
  // Kutta–Joukowski loads too: the induced drag of the half wing is the whole wing's.
  const std::vector<std::string> kj{"loads.force=\"kutta-joukowski\""};
  const RunReport whole_kj = sc.run(whole_file, "whole-kj", kj), half_kj = sc.run(half_file, "half-kj", kj);
  EXPECT_NEAR(half_kj.total.CL, whole_kj.total.CL, 1e-10 * whole_kj.total.CL);
  EXPECT_NEAR(half_kj.total.CD, whole_kj.total.CD, 1e-8 * whole_kj.total.CD);
}

TEST(ImagePlane, AHalfWingOverTheGroundIsTheWholeWingOverIt) {
  // [ground] and [symmetry] together: every segment has three images (in the ground, in the
  // symmetry plane, and in both, the last with the segment's own circulation). The half wing over
  // the ground must give the whole wing's loads over it, with half the unknowns: steady (dense LU,
  // and GMRES through the FMM product) and unsteady (a free wake shed for 12 steps).
  const fastwake_test::ScratchCase sc("images_two_planes");
  const std::string head =
      "[freestream]\nvelocity = [1.0, 0.0, 0.0]\n[reference]\narea = 8.0\npoint = [0.25, 0.0, 0.0]\n"
      "[output]\nvtk = false\n[solver]\ncore_model = \"none\"\nconvection = \"euler\"\n[wake]\nlength = 240.0\n"
      "[ground]\nheight = -0.5\n";
  const std::string steady = "[simulation]\ntype = \"steady\"\n", unsteady = "[simulation]\ntype = \"unsteady\"\ndt = 0.125\nsteps = 12\n";
  const std::string wing = "[[surface]]\nname = \"w\"\nchord = 1.0\nalpha_deg = 5.0\nspanwise_spacing = \"uniform\"\n";
  const std::string whole = wing + "span = 8.0\nspanwise_panels = 16\n";
  const std::string half = "[symmetry]\nplane = \"xz\"\n" + wing + "span = 4.0\nspanwise_panels = 8\norigin = [0.0, 2.0, 0.0]\n";
  const std::vector<std::string> gmres{"solver.linear=\"gmres\"", "solver.gmres.matvec=\"fmm\"", "solver.fmm.tolerance=1e-9"};
  struct Pair {
    const char* label;
    std::string kind;
    std::vector<std::string> sets;
    double tol;
  };
  for (const Pair& p : {Pair{"lu", steady, {}, 1e-10}, Pair{"gmres", steady, gmres, 1e-7}, Pair{"unsteady", unsteady, {}, 1e-9}}) {
    const std::string tag = p.label;
    const RunReport w = sc.run(sc.write(tag + "-whole.toml", p.kind + head + whole), tag + "-whole", p.sets);
    const RunReport h = sc.run(sc.write(tag + "-half.toml", p.kind + head + half), tag + "-half", p.sets);
    EXPECT_EQ(2 * h.bound_panels, w.bound_panels) << tag;
    EXPECT_NEAR(h.total.CL, w.total.CL, p.tol * w.total.CL) << tag;
    EXPECT_NEAR(h.total.CD, w.total.CD, 10 * p.tol * w.total.CD) << tag;
    EXPECT_NEAR(h.total.body.CM.y(), w.total.body.CM.y(), 10 * p.tol * std::abs(w.total.body.CM.y())) << tag;
  }
  // And the ground matters here: the whole wing without it lifts 20 % less.
  const std::string free = head.substr(0, head.find("[ground]"));
  const RunReport out = sc.run(sc.write("free.toml", steady + free + whole), "free");
  const RunReport in = sc.run(sc.write("lu-whole-again.toml", steady + head + whole), "in");
  EXPECT_GT(in.total.CL, 1.2 * out.total.CL);
}

/// A scratch folder with a hovering rotor case (2 blades, R = 1, Ω = 1, 3 revolutions) plus `extra`.
struct RotorCase : fastwake_test::ScratchCase {
  using ScratchCase::ScratchCase;
  fs::path write(const std::string& extra) const {
    return ScratchCase::write("r.toml", "[simulation]\ntype = \"unsteady\"\nrevolutions = 3\naverage_revolutions = 1\n"
                                        "[solver]\nconvection = \"euler\"\ncore_radius = 0.02\n"
                                        "[output]\nvtk = false\n"
                                        "[[surface]]\nname = \"rotor\"\ngenerator = \"rotor\"\nblades = 2\nradius = 1.0\n"
                                        "chord = 0.1\nroot_cutout = 0.2\ncollective_deg = 8.0\nchordwise_panels = 3\n"
                                        "spanwise_panels = 8\nomega = 1.0\ndpsi_deg = 15.0\n" + extra);
  }
  RunReport run(const std::string& extra, const std::string& out, const std::vector<std::string>& sets = {}) const {
    return ScratchCase::run(write(extra), out, sets);
  }
};

TEST(ImagePlane, TheFmmWithImagesMeetsItsToleranceAndARotorGainsThrustNearTheGround) {
  // A rotor at z/R = 0.5 over the ground: direct summation and the FMM (tolerance 1e-4, the error
  // watch at every 6th step comparing the wake-node velocities, images included, with direct
  // summation) agree; every wake node stays above the plane; the thrust exceeds the thrust out of
  // ground effect.
  const RotorCase rc("images_rotor");
  const std::string ground = "[ground]\nheight = -0.5\n";
  const RunReport free = rc.run("", "free", {"solver.evaluator=\"direct\""});
  const RunReport direct = rc.run(ground, "direct", {"solver.evaluator=\"direct\""});
  const RunReport fmm = rc.run(ground + "[solver.fmm]\ntolerance = 1e-4\nverify_every = 6\n", "fmm",
                               {"solver.evaluator=\"fmm\""});
  EXPECT_NEAR(fmm.groups_average.at(0).CT, direct.groups_average.at(0).CT, 1e-3 * direct.groups_average.at(0).CT);
  const nlohmann::json ev = rc.summary("fmm")["evaluator"];
  EXPECT_LT(ev["verify_max_rel_l2"].get<double>(), 1e-4);
  const double ct = fmm.groups_average.at(0).CT, ct_free = free.groups_average.at(0).CT;
  std::printf("rotor at z/R = 0.5: CT %.6f against %.6f out of ground effect (ratio %.3f)\n", ct, ct_free, ct / ct_free);
  EXPECT_GT(ct, 1.05 * ct_free);
  // The wake, run step by step: every node above the plane after every step.
  const CaseSpec c = read_case(rc.write("[ground]\nheight = -0.3\n"), {"solver.evaluator=\"direct\""});
  const Configuration cfg = build_configuration(c);
  const TimeSettings ts = resolve_time(c);
  UnsteadySolver solver(cfg.surfaces, frame_chains(cfg), c.freestream, unsteady_options(c, ts, &cfg),
                        resolve_reference(c, cfg.surfaces));
  solver.initialize();
  double lowest = INFINITY;
  for (int n = 0; n < ts.steps; ++n) {
    solver.advance();
    for (size_t s = 0; s < solver.num_surfaces(); ++s)
      for (Eigen::Index k = 0; k < solver.wake(s).nodes.cols(); ++k) lowest = std::min(lowest, solver.wake(s).nodes(2, k) + 0.3);
  }
  EXPECT_GE(lowest, 0.0);
}

TEST(ImagePlane, AClosedBodyNearTheGroundSolvesAlikeWithLuAndMatrixFreeGmres) {
  // The sphere case 0.5 radii above the ground, flow along it: the pinned LU and GMRES through the
  // FMM product (images included in both) give the same force, and potential flow pulls the sphere
  // towards the wall (the flow between them is faster: lower pressure).
  const fastwake_test::ScratchCase sc("images_sphere");
  const fs::path file = fs::path(FASTWAKE_SOURCE_DIR) / "cases/sphere/sphere.toml";
  const std::vector<std::string> base{"ground.height=-1.5", "output.vtk=false"};
  const RunReport lu = sc.run(file, "lu", base);
  std::vector<std::string> gmres = base;
  gmres.insert(gmres.end(), {"solver.linear=\"gmres\"", "solver.gmres.matvec=\"fmm\""});
  const RunReport gm = sc.run(file, "gmres", gmres);
  EXPECT_LT(lu.total.body.CF.z(), -0.01);
  EXPECT_NEAR(gm.total.body.CF.z(), lu.total.body.CF.z(), 1e-6 * std::abs(lu.total.body.CF.z()));
  EXPECT_NEAR(lu.total.body.CF.x(), 0.0, 1e-10);  // d'Alembert: still no drag
}

TEST(ImagePlane, PlanesThatCutTheSurfacesOrDoNotCloseAreRefused) {
  const RotorCase rc("images_errors");
  auto error_of = [&](const std::string& extra) -> std::string {
    try {
      build_configuration(read_case(rc.write(extra)));
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  // The blade sections at the 0.2 R root are 8° nose up: the plane z = 0 runs through them.
  std::string m = error_of("[ground]\nheight = 0.0\n");
  EXPECT_NE(m.find("r.toml:22: key 'ground.height': surface 'rotor.blade"), std::string::npos) << m;
  EXPECT_NE(m.find("reaches the ground plane"), std::string::npos) << m;
  // A ground tilted by 30° about x, 0.4 R below the hub: the blade tips reach it at some azimuth.
  m = error_of("[ground]\npoint = [0.0, 0.0, -0.4]\nnormal = [0.0, 0.5, 0.866]\n");
  EXPECT_NE(m.find("key 'ground.point'"), std::string::npos) << m;
  // A symmetry plane parallel to the ground (or at any angle but 90° to it): no finite set of images.
  m = error_of("[ground]\nheight = -1.0\n[symmetry]\nplane = \"xy\"\n");
  EXPECT_NE(m.find("r.toml:25: key 'symmetry.plane': expected a symmetry plane perpendicular to the ground"),
            std::string::npos) << m;
  m = error_of("[symmetry]\nplane = \"xz\"\n");
  EXPECT_NE(m.find("key 'symmetry.plane': the surfaces lie on both sides of the symmetry plane"), std::string::npos) << m;
  EXPECT_EQ(error_of("[ground]\nheight = -0.5\n"), "");
}

}  // namespace
}  // namespace fastwake
