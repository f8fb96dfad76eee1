// `fastwake study` and `fastwake plot`, run as separate processes (docs/study.md): the product of
// the axes and its labels, resuming, --force, a failing member, the table, the plots, and bad study
// files rejected before anything runs.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "process.hpp"

namespace {

namespace fs = std::filesystem;
using namespace fastwake_test;

#define EXPECT_HAS(text, part)                               \
  EXPECT_NE(std::string(text).find(part), std::string::npos) \
      << "text:     " << (text) << "\nexpected: ... " << (part) << " ...\n"

// A wing started impulsively, 4 steps: each member takes milliseconds.
const std::string kBase =
    "[simulation]\ntype = \"unsteady\"\nsteps = 4\ndt = 0.25\n"
    "[freestream]\nvelocity = [1.0, 0.0, 0.0]\n"
    "[solver]\nevaluator = \"direct\"\n"
    "[output]\nvtk = false\n"
    "[[surface]]\nname = \"wing\"\nspan = 4.0\nchord = 1.0\nalpha_deg = 5.0\nchordwise_panels = 2\nspanwise_panels = 4\n";

const std::string kAxes =
    "[[axis]]\nname = \"alpha\"\n"
    "[[axis.value]]\nlabel = \"3\"\nset = [\"surface[0].alpha_deg=3\"]\n"
    "[[axis.value]]\nlabel = \"6\"\nset = [\"surface[0].alpha_deg=6\"]\n"
    "[[axis]]\nname = \"panels\"\n"
    "[[axis.value]]\nlabel = \"coarse\"\nset = [\"surface[0].spanwise_panels=4\"]\n"
    "[[axis.value]]\nlabel = \"fine\"\nset = [\"surface[0].spanwise_panels=8\", \"surface[0].chordwise_panels=3\"]\n";

class Study : public ::testing::Test {
 protected:
  void SetUp() override {
    static std::atomic<int> counter{0};
    dir_ = fs::temp_directory_path() / ("fastwake_study_test_" + std::to_string(::getpid()) + "_" +
                                        std::to_string(counter++) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
    std::ofstream(dir_ / "base.toml") << kBase;
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  Result fastwake(const std::string& args) const {
    return run_command(quote(std::string(FASTWAKE_EXE)) + " " + args, dir_ / "stdout.txt", dir_ / "stderr.txt");
  }
  fs::path study(const std::string& text) const {
    const fs::path p = dir_ / "s.toml";
    std::ofstream(p) << "[study]\nname = \"t\"\ncase = \"base.toml\"\n" << text;
    return p;
  }
  /// study.csv as rows of fields (no quoted commas in these tests' values).
  std::vector<std::vector<std::string>> table() const {
    std::vector<std::vector<std::string>> rows;
    for (const std::string& l : lines(slurp(dir_ / "out" / "study.csv"))) rows.push_back(split(l));
    return rows;
  }
  fs::path dir_;
};

/// A PNG of at least w × h pixels and more than `bytes` bytes (a plot, not an empty canvas).
void expect_png(const fs::path& p, size_t bytes) {
  ASSERT_TRUE(fs::exists(p)) << p;
  const std::string s = slurp(p);
  ASSERT_GT(s.size(), bytes) << p;
  EXPECT_EQ(s.substr(1, 3), "PNG") << p;
  auto be32 = [&](size_t at) {
    return (static_cast<unsigned>(static_cast<unsigned char>(s[at])) << 24) | (static_cast<unsigned char>(s[at + 1]) << 16) |
           (static_cast<unsigned char>(s[at + 2]) << 8) | static_cast<unsigned char>(s[at + 3]);
  };
  EXPECT_GE(be32(16), 400u) << p;  // IHDR width
  EXPECT_GE(be32(20), 300u) << p;  // IHDR height
}

TEST_F(Study, RunsTheProductOfTheAxesAndTabulatesEveryMember) {
  const fs::path s = study("outputs = [\"total.CFz\", \"wing.CFx\"]\n" + kAxes +
                           "[[plot]]\nx = \"alpha\"\ny = \"total.CFz\"\nlines = \"panels\"\nfile = \"lift.png\"\n");
  const Result r = fastwake("study " + quote(s) + " --jobs 2 --out " + quote(dir_ / "out"));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto rows = table();
  ASSERT_EQ(rows.size(), 5u);  // header + 2 × 2 members
  const std::vector<std::string> header{"member", "alpha", "panels", "status", "wall_time_s", "wake_segments",
                                        "total.CFz", "wing.CFx", "message"};
  EXPECT_EQ(rows[0], header);
  // Last axis fastest; labels and folders follow the axes.
  EXPECT_EQ(rows[1][0], "alpha=3 panels=coarse");
  EXPECT_EQ(rows[2][0], "alpha=3 panels=fine");
  EXPECT_EQ(rows[4][0], "alpha=6 panels=fine");
  for (size_t i = 1; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i][3], "ok");
    // The table's value is the member's own summary.json average.
    const std::string folder = (rows[i][1] == "3" ? "alpha-3" : "alpha-6") + std::string("_panels-") + rows[i][2];
    const auto j = nlohmann::json::parse(slurp(dir_ / "out" / folder / "summary.json"));
    const double cfz = j["coefficients"]["average"]["total"]["CFz"].get<double>();
    EXPECT_NEAR(std::stod(rows[i][6]), cfz, 1e-11 * std::abs(cfz));  // CSV: 12 significant digits
  }
  // The overrides took effect: more lift at 6° than at 3°, and the fine lattice differs.
  EXPECT_GT(std::stod(rows[3][6]), 1.8 * std::stod(rows[1][6]));
  EXPECT_NE(rows[1][6], rows[2][6]);
  EXPECT_HAS(slurp(dir_ / "out" / "study.md"), "| alpha=6 panels=fine | 6 | fine | ok |");
  expect_png(dir_ / "out" / "lift.png", 10000);
}

TEST_F(Study, ResumesFinishedMembersForceRerunsThemAndSetAppliesToAll) {
  const fs::path s = study(kAxes);
  const std::string out = " --out " + quote(dir_ / "out");
  ASSERT_EQ(fastwake("study " + quote(s) + out).code, 0);
  const fs::path summary = dir_ / "out" / "alpha-3_panels-coarse" / "summary.json";
  const auto stamp = fs::last_write_time(summary);
  const Result again = fastwake("study " + quote(s) + out);
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_HAS(again.err, "done earlier (kept; --force reruns)");
  EXPECT_EQ(fs::last_write_time(summary), stamp);
  const Result forced = fastwake("study " + quote(s) + out + " --force --set simulation.steps=6");
  ASSERT_EQ(forced.code, 0) << forced.err;
  const auto j = nlohmann::json::parse(slurp(summary));
  EXPECT_EQ(j["steps"].get<int>(), 6);
}

TEST_F(Study, AFailingMemberIsReportedAndTheOthersStillRun) {
  const fs::path s = study(kAxes);
  // summary.json cannot be written where a folder holds its temporary name: the run fails late.
  fs::create_directories(dir_ / "out" / "alpha-6_panels-coarse" / "summary.json.partial");
  const Result r = fastwake("study " + quote(s) + " --out " + quote(dir_ / "out"));
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_HAS(r.err, "alpha=6 panels=coarse FAILED: exit code 1");
  EXPECT_HAS(r.err, "1 of 4 members failed");
  const auto rows = table();
  ASSERT_EQ(rows.size(), 5u);
  int ok = 0;
  for (size_t i = 1; i < rows.size(); ++i) {
    if (rows[i][0] == "alpha=6 panels=coarse") {
      EXPECT_EQ(rows[i][3], "failed");
      EXPECT_TRUE(rows[i][6].empty());
      EXPECT_HAS(rows[i].back(), "run.log");
    } else {
      ok += rows[i][3] == "ok";
    }
  }
  EXPECT_EQ(ok, 3);
}

/// `axes` axes a0, a1, … of `values` labelled values each (setting nothing).
std::string many_axes(int axes, int values) {
  std::string t;
  for (int a = 0; a < axes; ++a) {
    t += "[[axis]]\nname = \"a" + std::to_string(a) + "\"\n";
    for (int v = 0; v < values; ++v) t += "[[axis.value]]\nlabel = \"" + std::to_string(v) + "\"\nset = []\n";
  }
  return t;
}

TEST_F(Study, BadStudyFilesAreRejectedBeforeAnythingRuns) {
  struct Bad {
    std::string text, message;
  };
  const std::vector<Bad> bad{
      {"[[axis]]\nname = \"a\"\nvalues = 3\n", "s.toml:6: key 'axis[0].values': unknown key (known keys here: name value)"},
      {"[[axis]]\nname = \"a\"\n", "key 'axis[0].value': axis 'a' has no values"},
      {kAxes + "[[axis]]\nname = \"alpha\"\n[[axis.value]]\nlabel = \"x\"\n", "key 'axis[2].name': axis 'alpha' is defined twice"},
      {"[[axis]]\nname = \"a\"\n[[axis.value]]\nlabel = \"1\"\nset = [\"surface[0].chrod=2\"]\n",
       "s.toml:8: axis 'a' value '1': member a=1: --set surface[0].chrod=2: unknown key 'surface[0].chrod'; did you mean 'chord'?"},
      {"[[axis]]\nname = \"a\"\n[[axis.value]]\nlabel = \"1\"\nset = [\"surface[0].span=-1\"]\n",
       "member a=1: --set surface[0].span=-1: key 'surface[0].span'"},
      {kAxes + "[[plot]]\nx = \"beta\"\ny = \"total.CFz\"\n", "key 'plot[0].x': no axis 'beta'"},
      {"outputs = [\"total.CL\"]\n" + kAxes, "key 'study.outputs': no output 'total.CL'"},
      // A member too large for the machine is refused with the estimate (its case was built, and
      // allocated tens of GB, before).
      {"[[axis]]\nname = \"a\"\n[[axis.value]]\nlabel = \"1\"\nset = [\"surface[0].spanwise_panels=100000\", "
       "\"surface[0].chordwise_panels=10000\"]\n",
       "base.toml: the case needs about "},
      // Five axes of 10 values: 10^5 members from a few lines (each would be validated, then run).
      {many_axes(5, 10), "key 'study.axis': the axes make 100000 members, more than 10000; split the study"},
  };
  for (const Bad& b : bad) {
    const Result r = fastwake("study " + quote(study(b.text)) + " --out " + quote(dir_ / "out"));
    EXPECT_EQ(r.code, 2) << b.text;
    EXPECT_HAS(r.err, b.message);
    EXPECT_FALSE(fs::exists(dir_ / "out")) << "a member ran for:\n" << b.text;
  }
}

// On a cluster: --emit-slurm writes a job array whose task k runs member k (--member k) and a
// table job (--collect). Run here with bash as Slurm would run them (SLURM_ARRAY_TASK_ID set per
// task), they give the local --jobs 2 run's table, wall times aside. A task that is never run is
// a failed row of the collected table; --member beyond the study is an input error.
TEST_F(Study, ASlurmJobArrayGivesTheLocalRunsTable) {
  const fs::path s = study("outputs = [\"total.CFz\", \"wing.CFx\"]\n" + kAxes);
  ASSERT_EQ(fastwake("study " + quote(s) + " --jobs 2 --out " + quote(dir_ / "out")).code, 0);
  const fs::path cluster = dir_ / "cluster";
  Result r = fastwake("study " + quote(s) + " --emit-slurm --jobs 2 --threads 1 --out " + quote(cluster));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_HAS(r.out, "study.slurm (4 array tasks)");
  const std::string array = slurp(cluster / "study.slurm");
  EXPECT_HAS(array, "#SBATCH --array=0-3%2\n");
  EXPECT_HAS(array, "#SBATCH --cpus-per-task=1\n");
  EXPECT_HAS(array, "--member \"${SLURM_ARRAY_TASK_ID");
  EXPECT_HAS(slurp(cluster / "submit.sh"), "sbatch --parsable --dependency=afterany:");
  EXPECT_FALSE(fs::exists(cluster / "alpha-3_panels-coarse")) << "--emit-slurm runs nothing";
  auto task = [&](int k) {
    return run_command("SLURM_ARRAY_TASK_ID=" + std::to_string(k) + " bash " + quote(cluster / "study.slurm"), dir_ / "t.out",
                       dir_ / "t.err");
  };
  for (int k : {0, 1, 3}) ASSERT_EQ(task(k).code, 0) << k;
  // Task 2 has not run yet: the table says so.
  ASSERT_EQ(run_command("bash " + quote(cluster / "collect.slurm"), dir_ / "c.out", dir_ / "c.err").code, 1);
  std::vector<std::vector<std::string>> partial;
  for (const std::string& l : lines(slurp(cluster / "study.csv"))) partial.push_back(split(l));
  ASSERT_EQ(partial.size(), 5u);
  EXPECT_EQ(partial[3][3], "failed");
  EXPECT_HAS(partial[3].back(), "not run or not finished (no summary.json)");
  ASSERT_EQ(task(2).code, 0);
  ASSERT_EQ(run_command("bash " + quote(cluster / "collect.slurm"), dir_ / "c.out", dir_ / "c.err").code, 0);
  std::vector<std::vector<std::string>> slurm;
  for (const std::string& l : lines(slurp(cluster / "study.csv"))) slurm.push_back(split(l));
  const auto local = table();
  ASSERT_EQ(slurm.size(), local.size());
  for (size_t i = 0; i < local.size(); ++i) {
    ASSERT_EQ(slurm[i].size(), local[i].size());
    for (size_t c = 0; c < local[i].size(); ++c) {
      if (c == 4) continue;  // wall_time_s
      EXPECT_EQ(slurm[i][c], local[i][c]) << "row " << i << ", column " << local[0][c];
    }
  }
  r = fastwake("study " + quote(s) + " --member 4 --out " + quote(cluster));
  EXPECT_EQ(r.code, 2);
  EXPECT_HAS(r.err, "--member 4: the study has members 0 to 3");
  r = fastwake("check " + quote(s));
  EXPECT_HAS(r.out, "  member 2: alpha=6 panels=coarse\n");
  // A study name is not shell text: the scripts use it made safe.
  std::ofstream(dir_ / "odd.toml") << "[study]\nname = \"climb test \\\"$(touch x)\\\"\"\ncase = \"base.toml\"\n" << kAxes;
  ASSERT_EQ(fastwake("study " + quote(dir_ / "odd.toml") + " --emit-slurm --out " + quote(dir_ / "odd")).code, 0);
  EXPECT_HAS(slurp(dir_ / "odd" / "study.slurm"), "#SBATCH --job-name=climb_test_---touch_x--\n");
  EXPECT_EQ(slurp(dir_ / "odd" / "submit.sh").find("$(touch"), std::string::npos);
  r = fastwake("study " + quote(s) + " --emit-slurm --out " + quote(dir_ / "with space"));
  EXPECT_EQ(r.code, 2);
  EXPECT_HAS(r.err, "which #SBATCH --output cannot hold; choose another with --out");
}

TEST_F(Study, PlotWritesTheLoadHistoriesOfARun) {
  ASSERT_EQ(fastwake("run " + quote(dir_ / "base.toml") + " --quiet --out " + quote(dir_ / "run")).code, 0);
  const Result r = fastwake("plot " + quote(dir_ / "run"));
  ASSERT_EQ(r.code, 0) << r.err;
  expect_png(dir_ / "run" / "plots" / "loads.png", 20000);
  expect_png(dir_ / "run" / "plots" / "spanwise.png", 10000);
  const Result missing = fastwake("plot " + quote(dir_ / "nowhere"));
  EXPECT_EQ(missing.code, 2);
  EXPECT_HAS(missing.err, "fastwake plot: error:");
}

}  // namespace
