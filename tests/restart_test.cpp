// Checkpoint and restart (solvers/checkpoint.hpp, output.checkpoint_every, fastwake run --restart):
// a run continued from its checkpoint writes the uninterrupted run's loads.csv bit for bit; a
// changed case or a damaged checkpoint is refused; a run killed with SIGKILL at any moment leaves
// a checkpoint it can go on from.
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "core/case.hpp"
#include "solvers/checkpoint.hpp"
#include "solvers/run.hpp"
#include "tests/process.hpp"
#include "tests/scratch_case.hpp"

namespace fastwake {
namespace {

namespace fs = std::filesystem;
using fastwake_test::slurp;

/// A two-bladed hovering rotor, 2 revolutions of 24 steps, window of the last revolution (so the
/// restart at step 30 falls inside it), probes averaged over the window, with `extra` keys.
std::string rotor_case(const std::string& extra) {
  return "[simulation]\ntype = \"unsteady\"\nrevolutions = 2\naverage_revolutions = 1\n"
         "[solver]\ncore_model = \"vatistas\"\ncore_radius = 0.01\n" + extra +
         "\n[output]\nvtk = false\nprobes_average = true\nprobes = [[0.5, 0.0, -0.2], [0.0, 0.7, -0.3]]\n"
         "[[surface]]\nname = \"rotor\"\ngenerator = \"rotor\"\nblades = 2\nradius = 1.0\nchord = 0.1\n"
         "root_cutout = 0.2\ncollective_deg = 8.0\nchordwise_panels = 3\nspanwise_panels = 6\nomega = 1.0\n"
         "dpsi_deg = 15.0\n";
}

struct Restart : fastwake_test::ScratchCase {
  using ScratchCase::ScratchCase;
  RunReport run_in(const fs::path& file, const fs::path& out, const std::vector<std::string>& sets, bool restart = false,
                   int threads = 0) const {
    RunOptions o;
    o.out_dir = out;
    o.quiet = true;
    o.restart = restart;
    o.threads = threads;
    return run_case(read_case(file, sets), o);
  }
};

TEST(Restart, GoesOnBitForBitWithEveryEvaluatorAndScheme) {
  // 48 steps uninterrupted, against the same run with a checkpoint at step 30 that stopped later
  // (its loads.csv cut in the middle of a row after it, as a killed run leaves it) and was
  // continued from that checkpoint: loads.csv, spanwise.csv, azimuthal.csv and probes.csv the same
  // bytes, the averaged coefficients the same bits.
  const Restart rc("restart_bits");
  struct Variant {
    const char* label;
    std::string solver;
  };
  for (const Variant& v : {Variant{"direct-euler", "evaluator = \"direct\"\nconvection = \"euler\""},
                           Variant{"fmm-pc", "evaluator = \"fmm\"\nconvection = \"predictor-corrector\""},
                           Variant{"auto-ab2-gmres", "evaluator = \"auto\"\nconvection = \"adams-bashforth2\"\nlinear = \"gmres\""}}) {
    const std::string tag = v.label;
    const fs::path file = rc.write(tag + ".toml", rotor_case(v.solver));
    const fs::path whole = rc.dir / (tag + "-whole"), cut = rc.dir / (tag + "-cut");
    const RunReport a = rc.run_in(file, whole, {});
    rc.run_in(file, cut, {"output.checkpoint_every=30"});
    ASSERT_TRUE(fs::exists(checkpoint_file(cut))) << tag;
    EXPECT_EQ(Checkpoint::read(checkpoint_file(cut)).step, 30) << tag;
    {
      // What a kill at step 41 leaves: rows up to 40 and half of row 41.
      const std::vector<std::string> rows = fastwake_test::lines(slurp(cut / "loads.csv"));
      std::ofstream out(cut / "loads.csv", std::ios::trunc);
      for (size_t i = 0; i <= 41; ++i) out << rows[i] << "\n";
      out << rows[42].substr(0, rows[42].size() / 2);
      for (const char* f : {"summary.json", "spanwise.csv", "azimuthal.csv", "probes.csv"}) fs::remove(cut / f);
    }
    const RunReport b = rc.run_in(file, cut, {"output.checkpoint_every=30"}, true);
    for (const char* f : {"loads.csv", "spanwise.csv", "azimuthal.csv", "probes.csv"})
      EXPECT_EQ(slurp(whole / f), slurp(cut / f)) << tag << ": " << f;
    EXPECT_EQ(fastwake_test::lines(slurp(cut / "loads.csv")).size(), 50u) << tag;  // header and steps 0 … 48
    EXPECT_EQ(a.groups_average.at(0).CT, b.groups_average.at(0).CT) << tag;
    EXPECT_EQ(a.window_steps, b.window_steps) << tag;
  }
}

TEST(Restart, AChangedCaseOrADamagedCheckpointIsRefused) {
  const Restart rc("restart_refused");
  const fs::path file = rc.write("r.toml", rotor_case("evaluator = \"direct\"\nconvection = \"euler\""));
  const fs::path out = rc.dir / "out";
  rc.run_in(file, out, {"output.checkpoint_every=20"});
  auto error_of = [&](const std::vector<std::string>& sets) -> std::string {
    try {
      rc.run_in(file, out, sets, true);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  // Another collective: refused, naming the key and both values; the checkpoint interval may change.
  std::string m = error_of({"output.checkpoint_every=20", "surface[0].collective_deg=9.0"});
  EXPECT_NE(m.find("the case differs from the one the checkpoint (step 40) was written for"), std::string::npos) << m;
  EXPECT_NE(m.find("surface[0].collective_deg (was 8.0, now 9.0)"), std::string::npos) << m;
  EXPECT_EQ(error_of({"output.checkpoint_every=7"}), "");
  // A damaged file: one byte of its data changed.
  rc.run_in(file, out, {"output.checkpoint_every=20"});
  {
    std::fstream f(checkpoint_file(out), std::ios::in | std::ios::out | std::ios::binary);
    f.seekg(0, std::ios::end);
    const auto size = static_cast<long>(f.tellg());
    f.seekp(size - 64);
    f.put('\x5a');
  }
  m = error_of({"output.checkpoint_every=20"});
  EXPECT_NE(m.find("--restart " + out.string() + ": checkpoint"), std::string::npos) << m;
  // No checkpoint at all.
  fs::remove(checkpoint_file(out));
  m = error_of({});
  EXPECT_NE(m.find("no such file"), std::string::npos) << m;
}

TEST(Restart, AKilledRunLeavesACheckpointToGoOnFrom) {
  // SIGKILL at 6 moments of a run that writes a checkpoint every step (30–90 % of the command's
  // own time): each time the checkpoint in place reads back whole (its checksum matches), and the
  // run continued from it ends with the uninterrupted run's loads.csv.
  const Restart rc("restart_kill");
  const fs::path file = rc.write("r.toml", rotor_case("evaluator = \"direct\"\nconvection = \"euler\""));
  const fs::path whole = rc.dir / "whole", out = rc.dir / "out";
  rc.run_in(file, whole, {"output.checkpoint_every=1"}, false, 1);  // one thread, as the killed runs
  // The kill moments as fractions of the whole command's own time (its start-up included).
  auto spawn = [&]() {
    const pid_t pid = fork();
    if (pid == 0) {
      execl(FASTWAKE_EXE, FASTWAKE_EXE, "run", file.c_str(), "--quiet", "--threads", "1", "--out", out.c_str(), "--set",
            "output.checkpoint_every=1", static_cast<char*>(nullptr));
      _exit(127);
    }
    return pid;
  };
  const auto t0 = std::chrono::steady_clock::now();
  {
    const pid_t pid = spawn();
    ASSERT_GE(pid, 0);
    int status = 0;
    waitpid(pid, &status, 0);
    ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  }
  const double total_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  int restarted = 0;
  // On a loaded machine the killed runs can start slower than the measured one, so that every kill
  // falls before the first checkpoint: then later moments are tried too.
  for (double fraction : {0.3, 0.45, 0.6, 0.7, 0.8, 0.9, 1.2, 1.6, 2.2, 3.0}) {
    if (fraction > 1 && restarted > 0) break;
    const auto delay_ms = static_cast<int>(fraction * total_ms);
    fs::remove_all(out);
    const pid_t pid = spawn();
    ASSERT_GE(pid, 0);
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
    kill(pid, SIGKILL);
    int status = 0;
    waitpid(pid, &status, 0);
    if (!fs::exists(checkpoint_file(out))) continue;  // killed before its first checkpoint
    const Checkpoint cp = Checkpoint::read(checkpoint_file(out));  // throws if damaged
    EXPECT_GE(cp.step, 0);
    if (fs::exists(out / "summary.json")) continue;  // finished before the kill
    rc.run_in(file, out, {"output.checkpoint_every=1"}, true, 1);
    EXPECT_EQ(slurp(whole / "loads.csv"), slurp(out / "loads.csv")) << "killed after " << delay_ms << " ms at step " << cp.step;
    ++restarted;
  }
  EXPECT_GT(restarted, 0) << "no kill fell inside the run; lengthen it";
}

}  // namespace
}  // namespace fastwake
