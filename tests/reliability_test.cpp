// Reliability (issue 25): cases that cannot fit the machine are refused before any work with the
// estimate, degenerate generated panels are refused naming the surface and panel, and the thread
// count does not change a whole rotor run's loads.csv.
#include <gtest/gtest.h>

#include <filesystem>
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

// Two coincident plates make a singular influence matrix at step 0, before any loads exist: the run
// stops with exit code 3 naming the step and the cause, keeps loads.csv (its header), and does not
// crash writing a state that has no loads yet (it once did, in the VTK writer).
TEST(Faults, CoincidentSurfacesStopAtStepZeroWithExitThree) {
  fastwake_test::ScratchCase s("faults_coincident");
  const fs::path c = s.write("twin.toml", unsteady_plates("0.25", 4, "[1, 0, 0]", {"a", "b"}));
  const Result r = command(s, "run " + quote(c) + " --out " + quote(s.dir / "out"));
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_HAS(r.err, "simulation stopped at step 0: the influence matrix is singular");
  EXPECT_HAS(r.err, "coincident or overlapping surfaces");
  EXPECT_HAS(slurp(s.dir / "out" / "loads.csv"), "step,time,CFx");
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
