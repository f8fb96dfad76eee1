// Reliability (issue 25): cases that cannot fit the machine are refused before any work with the
// estimate, degenerate generated panels are refused naming the surface and panel, and the thread
// count does not change a whole rotor run's loads.csv.
#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "core/case.hpp"
#include "process.hpp"
#include "scratch_case.hpp"
#include "solvers/resources.hpp"

namespace fs = std::filesystem;
using fastwake_test::quote;
using fastwake_test::Result;
using fastwake_test::run_command;
using fastwake_test::slurp;

#define EXPECT_HAS(text, part) \
  EXPECT_NE(std::string(text).find(part), std::string::npos) << "text:     " << (text) << "\nexpected: ... " << (part) << " ...\n"

namespace {

const fs::path kRotor = fs::path(FASTWAKE_SOURCE_DIR) / "cases" / "caradonna-tung" / "collective-8.toml";

Result command(const fastwake_test::ScratchCase& s, const std::string& args) {
  return run_command(std::string(FASTWAKE_EXE) + " " + args, s.dir / "out.txt", s.dir / "err.txt");
}

/// An unsteady case of flat plates (span 4, chord 1, 5 degrees), one per name, all at the origin.
std::string unsteady_plates(const std::string& dt, int steps, const std::string& freestream, const std::vector<std::string>& names) {
  std::string t = "[simulation]\ntype = \"unsteady\"\ndt = " + dt + "\nsteps = " + std::to_string(steps) +
                  "\n[freestream]\nvelocity = " + freestream + "\n";
  for (const std::string& n : names) t += "[[surface]]\nname = \"" + n + "\"\nspan = 4\nchord = 1\nalpha_deg = 5\n";
  return t;
}

}  // namespace

// 10^5 x 10^4 panels per blade: an influence matrix of 3.2e19 bytes. `check` and `run` refuse it at
// once (nothing is allocated), with the estimate and what to change.
TEST(Resources, AHugeCaseIsRefusedBeforeAnythingIsBuilt) {
  fastwake_test::ScratchCase s("resources_huge");
  const std::string sets = " --set surface.0.spanwise_panels=100000 --set surface.0.chordwise_panels=10000";
  for (const char* cmd : {"check ", "run --quiet "}) {
    const std::string out = std::string(cmd) == "check " ? "" : " --out " + quote(s.dir / "out");
    const Result r = command(s, cmd + quote(kRotor) + sets + out);
    EXPECT_EQ(r.code, 2) << cmd << r.err;
    EXPECT_HAS(r.err, "collective-8.toml: the case needs about ");
    EXPECT_HAS(r.err, "influence matrix ");
    EXPECT_HAS(r.err, "(2000000000 bound panels)");
    EXPECT_HAS(r.err, "solver.gmres.matvec = \"fmm\"");
    EXPECT_FALSE(fs::exists(s.dir / "out" / "loads.csv"));
  }
  // The estimate itself: two N x N doubles for LU, none through the FMM.
  fastwake::CaseSpec c = fastwake::read_case(kRotor);
  const fastwake::ResourceEstimate lu = fastwake::estimate_resources(c);
  EXPECT_EQ(lu.bound_panels, 180);
  EXPECT_DOUBLE_EQ(lu.matrix_bytes, 2 * 8.0 * 180 * 180);
  // 9 revolutions at 10 degrees: 324 rows of 2 x 15 + 1 segments on each of the 2 blades.
  EXPECT_EQ(lu.wake_segments, 2L * 324 * 31);
  c.linear = fastwake::LinearSolverKind::Gmres;
  c.gmres_matvec = fastwake::GmresMatvec::Fast;
  EXPECT_EQ(fastwake::estimate_resources(c).matrix_bytes, 0.0);
}

// simulation.max_memory: a size with its unit; too small a limit refuses the default case.
TEST(Resources, MaxMemoryOverridesTheMachinesLimit) {
  fastwake_test::ScratchCase s("resources_limit");
  const Result small = command(s, "check " + quote(kRotor) + " --set 'simulation.max_memory=\"1 MiB\"'");
  EXPECT_EQ(small.code, 2);
  EXPECT_HAS(small.err, "more than the 1.0 MiB of simulation.max_memory");
  const Result big = command(s, "check " + quote(kRotor) + " --set 'simulation.max_memory=\"64 GiB\"'");
  EXPECT_EQ(big.code, 0) << big.err;
  EXPECT_HAS(big.out, "limit 64 GiB (simulation.max_memory)");
  const Result bytes = command(s, "check " + quote(kRotor) + " --set simulation.max_memory=2e9");
  EXPECT_EQ(bytes.code, 0) << bytes.err;
  EXPECT_HAS(bytes.out, "limit 1.9 GiB");
  const Result bad = command(s, "check " + quote(kRotor) + " --set 'simulation.max_memory=\"lots\"'");
  EXPECT_EQ(bad.code, 2);
  EXPECT_HAS(bad.err, "key 'simulation.max_memory': expected a positive number of bytes or a size with its unit");
}

// Surfaces that cannot both be there are refused before any work (exit code 2), naming both:
// a surface given twice, one mesh crossing itself, a wing inside a sphere and partly inside it,
// and two overlapping spheres.
TEST(Geometry, OverlappingAndIntersectingSurfacesAreRefused) {
  fastwake_test::ScratchCase s("geometry_overlap");
  const auto refused = [&](const std::string& args, const std::string& message) {
    const Result r = command(s, "check " + args);
    EXPECT_EQ(r.code, 2) << args << ": " << r.err;
    EXPECT_HAS(r.err, message);
  };
  const fs::path twin = s.write("twin.toml", unsteady_plates("0.25", 4, "[1, 0, 0]", {"a", "b"}));
  refused(quote(twin), "surface 'b': the centre of its panel 1 (chordwise 1, spanwise 1) lies on panel 1 (chordwise 1, spanwise 1) of "
                       "surface 'a': coincident or overlapping surfaces");
  // Placed by frames: the same plate moved by a frame onto the other one is coincident too.
  const fs::path framed = s.write("framed.toml", unsteady_plates("0.25", 4, "[1, 0, 0]", {"a"}) +
                                                     "[[frame]]\nname = \"f\"\norigin = [0, 0, 1]\n"
                                                     "[[surface]]\nname = \"b\"\nframe = \"f\"\nspan = 4\nchord = 1\nalpha_deg = 5\n"
                                                     "origin = [0, 0, -1]\n");
  refused(quote(framed), "coincident or overlapping surfaces");

  // Two unit cubes in one closed mesh, the second shifted by (0.5, 0.4, 0.3): their faces cross.
  // With the shift (0.5, 0.5, 0.5) the crossing runs exactly along the faces' diagonals.
  for (const char* shift : {"0.5 0.4 0.3", "0.5 0.5 0.5"}) {
    std::istringstream d(shift);
    double dx = 0, dy = 0, dz = 0;
    d >> dx >> dy >> dz;
    std::ostringstream obj;
    for (int c = 0; c < 2; ++c)
      for (int v = 0; v < 8; ++v) obj << "v " << c * dx + (v >> 2) << ' ' << c * dy + ((v >> 1) & 1) << ' ' << c * dz + (v & 1) << '\n';
    for (int c = 0; c < 2; ++c)
      for (const char* f : {"1 2 4 3", "5 7 8 6", "1 5 6 2", "3 4 8 7", "1 3 7 5", "2 6 8 4"}) {
        std::istringstream q(f);
        obj << 'f';
        for (int k; q >> k;) obj << ' ' << k + 8 * c;
        obj << '\n';
      }
    s.write("cubes.obj", obj.str());
    const fs::path mesh = s.write("cubes.toml", "[simulation]\ntype = \"steady\"\n[freestream]\nvelocity = [1, 0, 0]\n"
                                                "[reference]\nvelocity = 1\narea = 1\nlength = 1\n"
                                                "[[surface]]\nname = \"blob\"\ngenerator = \"mesh\"\nfile = \"cubes.obj\"\n");
    refused(quote(mesh), "surface 'blob' crosses itself: panel ");  // "panel i and panel j intersect"
  }

  const std::string ball = "[simulation]\ntype = \"steady\"\n[freestream]\nvelocity = [1, 0, 0]\n"
                           "[[surface]]\nname = \"ball\"\ngenerator = \"sphere\"\nradius = 1\n";
  const fs::path inside = s.write("inside.toml", ball + "[[surface]]\nname = \"wing\"\nspan = 0.4\nchord = 0.2\norigin = [-0.1, -0.2, 0]\n");
  refused(quote(inside), "surface 'wing' lies inside the closed body 'ball'; the flow inside a closed body is not the flow about it");
  // Span 4 through the unit sphere, centred: of its 8 cosine-spaced strips (nodes at y = 2 cos(j pi / 8):
  // strip centres at |y| = 0.38, 1.09, 1.63, 1.92) the middle two are inside, 2 x 4 of its 32 panels,
  // the first in index order at chordwise 1, spanwise 4.
  refused(quote(inside) + " --set surface.1.span=4 --set 'surface.1.origin=[-0.1, 0, 0]'",
          "surface 'wing': 8 of its 32 panels lie inside the closed body 'ball' (the first: panel 4 (chordwise 1, spanwise 4))");
  const fs::path two = s.write("two.toml", ball + "[[surface]]\nname = \"other\"\ngenerator = \"sphere\"\nradius = 1\ncenter = [1.5, 0, 0]\n");
  refused(quote(two), "panels lie inside the closed body 'other'");
  // Apart, the spheres are a valid case.
  const Result r = command(s, "check " + quote(two) + " --set 'surface.1.center=[2.5, 0, 0]'");
  EXPECT_EQ(r.code, 0) << r.err;
}

// A chord of 1e-300 (aspect_ratio = 1e300) once crashed `run`; a flat plate's chord of 1e-300 made a
// singular matrix. Both are refused as degenerate panels by `check` and by `run`, exit code 2.
TEST(Geometry, DegeneratePanelsAreRefusedNamingTheSurfaceAndPanel) {
  fastwake_test::ScratchCase s("geometry_degenerate");
  for (const char* cmd : {"check ", "run --quiet "}) {
    const std::string out = std::string(cmd) == "check " ? "" : " --out " + quote(s.dir / "out");
    const Result r = command(s, cmd + quote(kRotor) + " --set surface.0.aspect_ratio=1e300" + out);
    EXPECT_EQ(r.code, 2) << cmd << r.err;
    EXPECT_HAS(r.err, "surface 'rotor.blade0': panel 1 (chordwise 1, spanwise 1) has area ");
    EXPECT_HAS(r.err, "a degenerate panel");
  }
  const fs::path wing = fs::path(FASTWAKE_SOURCE_DIR) / "cases" / "wing" / "ar8-alpha5.toml";
  const Result plate = command(s, "check " + quote(wing) + " --set surface.0.chord=1e-300");
  EXPECT_EQ(plate.code, 2) << plate.err;
  EXPECT_HAS(plate.err, "a degenerate panel");
}

// The default rotor, shortened to 2 revolutions: loads.csv is the same file for 1 and 2 threads,
// with direct summation and through the FMM (every evaluator sums in a fixed order).
TEST(Determinism, RotorLoadsAreTheSameBytesForOneAndTwoThreads) {
  fastwake_test::ScratchCase s("determinism");
  for (const std::string evaluator : {"direct", "fmm"}) {
    const std::string sets = " --set simulation.revolutions=2 --set output.vtk=false --set solver.evaluator=" + evaluator;
    for (const char* threads : {"1", "2"}) {
      const Result r = command(s, "run --quiet " + quote(kRotor) + sets + " --threads " + threads + " --out " +
                                       quote(s.dir / (evaluator + threads)));
      ASSERT_EQ(r.code, 0) << r.err;
    }
    const std::string one = slurp(s.dir / (evaluator + "1") / "loads.csv");
    EXPECT_GT(one.size(), 1000u);
    EXPECT_EQ(one, slurp(s.dir / (evaluator + "2") / "loads.csv")) << evaluator;
  }
}

// Two plates 10^-7 apart (not coincident to the geometry check's 10^-9 of the size) make an
// influence matrix singular to working precision at step 0, before any loads exist: the run stops
// with exit code 3 naming the step and the cause, keeps loads.csv (its header), and does not crash
// writing a state that has no loads yet (it once did, in the VTK writer).
TEST(Faults, NearlyCoincidentSurfacesStopAtStepZeroWithExitThree) {
  fastwake_test::ScratchCase s("faults_coincident");
  const fs::path c = s.write("twin.toml", unsteady_plates("0.25", 4, "[1, 0, 0]", {"a", "b"}));
  const Result r = command(s, "run " + quote(c) + " --set 'surface.1.origin=[0, 0, 1e-7]' --out " + quote(s.dir / "out"));
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_HAS(r.err, "simulation stopped at step 0: the influence matrix is singular to working precision (condition estimate ");
  EXPECT_HAS(r.err, "of surface 'b'; coincident, overlapping or colliding surfaces");
  EXPECT_HAS(slurp(s.dir / "out" / "loads.csv"), "step,time,CFx");
}

// The same plates solved by GMRES (no preconditioner, restarts of 5) to 1e-10: the residual stalls
// at the system's rounding floor, 2.9e-8, more than 100 times the tolerance, and the run stops
// (exit code 3) naming the ring with the largest residual. At 1e-8 the plates 10^-2 apart converge.
TEST(Faults, AStagnatingGmresStopsTheRun) {
  fastwake_test::ScratchCase s("faults_gmres");
  const fs::path c = s.write("twin.toml", unsteady_plates("0.25", 4, "[1, 0, 0]", {"a", "b"}));
  const std::string gmres = " --set solver.linear=\"gmres\" --set solver.gmres.restart=5 --set solver.gmres.preconditioner=\"none\"";
  Result r = command(s, "run --quiet " + quote(c) + " --set 'surface.1.origin=[0, 0, 1e-7]'" + gmres +
                            " --set solver.gmres.tolerance=1e-10 --out " + quote(s.dir / "out"));
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_HAS(r.err, "simulation stopped at step 0: GMRES stagnated at relative residual ");
  EXPECT_HAS(r.err, "(tolerance 1e-10): a whole restart cycle of 5 made no progress, more than 100 times the tolerance; "
                    "the largest residual is at panel ");
  r = command(s, "run --quiet " + quote(c) + " --set 'surface.1.origin=[0, 0, 1e-2]'" + gmres + " --out " + quote(s.dir / "apart"));
  EXPECT_EQ(r.code, 0) << r.err;
}

// A plate falling onto another (a frame moving at -1 in z, dt 0.1) closes the gap to `gap` at
// step 5: the influence matrix is refactorised every step (relative motion) and the condition
// watch stops the run there (exit code 3) naming the step, the estimate and a ring of the moving
// plate, with steps 0 to 4 kept in loads.csv. A gap of 10^-3 is not stopped.
TEST(Faults, ACollisionStopsTheRunWhereTheMatrixBecomesSingular) {
  fastwake_test::ScratchCase s("faults_collision");
  const std::string two = "[simulation]\ntype = \"unsteady\"\ndt = 0.1\nsteps = 7\n[freestream]\nvelocity = [1, 0, 0]\n"
                          "[[frame]]\nname = \"falling\"\nvelocity = [0, 0, -1]\n"
                          "[[surface]]\nname = \"lower\"\nspan = 4\nchord = 1\n"
                          "[[surface]]\nname = \"upper\"\nframe = \"falling\"\nspan = 4\nchord = 1\n";
  const fs::path c = s.write("collide.toml", two);
  struct Gap {
    const char* origin;
    int code;
    const char* cause;
  };
  for (const Gap& g : {Gap{"0.5", 3, "the influence matrix is singular (its LU has a zero pivot)"},
                       Gap{"0.50001", 3, "the influence matrix's condition estimate grew from "},
                       Gap{"0.501", 0, ""}}) {
    const fs::path out = s.dir / (std::string("out") + g.origin);
    const Result r = command(s, "run --quiet " + quote(c) + " --set 'frame.0.origin=[0, 0, " + g.origin + "]' --out " + quote(out));
    ASSERT_EQ(r.code, g.code) << g.origin << ": " << r.err;
    if (g.code == 0) continue;
    EXPECT_HAS(r.err, std::string("simulation stopped at step 5: ") + g.cause);
    EXPECT_HAS(r.err, "its most nearly dependent column is panel ");
    EXPECT_HAS(r.err, "of surface 'upper'");
    const std::vector<std::string> rows = fastwake_test::lines(slurp(out / "loads.csv"));
    ASSERT_EQ(rows.size(), 6u) << "the header and steps 0 to 4";
    EXPECT_EQ(rows.back().rfind("4,0.4,", 0), 0u) << rows.back();
  }
}

// A wake that leaves the configuration by more than 10^6 of its size stops the run (exit code 3)
// naming the node, its wake and the distance; here a plate of span 4 in a stream of 10^7 per time
// unit, whose wake, shed at step 1, is carried 10^7 away by step 2.
TEST(Faults, ARunawayWakeStopsWithTheNodeAndItsWake) {
  fastwake_test::ScratchCase s("faults_runaway");
  const fs::path c = s.write("fast.toml", unsteady_plates("1", 3, "[1e7, 0, 0]", {"wing"}));
  const Result r = command(s, "run " + quote(c) + " --out " + quote(s.dir / "out"));
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_HAS(r.err, "simulation stopped at step 2: node 1 (row 1) of the wake of 'wing'");
  EXPECT_HAS(r.err, "of the wake of 'wing' is 1e+07 from the origin, more than 10^6 times the configuration's size");
  EXPECT_HAS(slurp(s.dir / "out" / "loads.csv"), "\n1,1,");
}

// Found by fuzz_case: an array index of 20 digits in a --set path threw std::out_of_range from
// stoul, which `fastwake` reported with exit code 1 instead of 2.
TEST(Fuzzed, AHugeSetIndexIsAnInputError) {
  EXPECT_THROW(fastwake::read_case(kRotor, {"surface.99999999999999999999.chord=1"}), fastwake::InputError);
  EXPECT_THROW(fastwake::read_case(kRotor, {"surface[99999999999999999999].chord=1"}), fastwake::InputError);
}
