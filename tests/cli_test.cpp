// The `fastwake` command line, run as a separate process (docs/cli.md):
// exit codes, messages on stderr, and the files a run leaves in its output folder.
#include <gtest/gtest.h>

#include <algorithm>

#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "process.hpp"

using namespace fastwake_test;

namespace fs = std::filesystem;

#define EXPECT_HAS(text, part)                                                                 \
  EXPECT_NE(std::string(text).find(part), std::string::npos)                                   \
      << "text:     " << (text) << "\nexpected: ... " << (part) << " ...\n"

namespace {

const fs::path kSource = FASTWAKE_SOURCE_DIR;
const fs::path kWing = kSource / "cases" / "wing" / "ar8-alpha5.toml";
// Small lattices keep every run well under a second.
const std::string kSmall = " --set surface.0.chordwise_panels=2 --set surface.0.spanwise_panels=6";

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    static std::atomic<int> counter{0};
    std::random_device rd;
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("fastwake_cli_test_" + std::to_string(::getpid()) + "_" +
                                        std::to_string(rd()) + "_" + std::to_string(counter++) + "_" + info->name());
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  /// Runs `fastwake ARGS` (ARGS already shell-quoted) from `cwd`; returns the exit code and output.
  Result fastwake(const std::string& args, const fs::path& cwd = {}) const {
    std::string cmd;
    if (!cwd.empty()) cmd = "cd " + quote(cwd) + " && ";
    return run_command(cmd + quote(std::string(FASTWAKE_EXE)) + " " + args, dir_ / "stdout.txt", dir_ / "stderr.txt");
  }

  fs::path write(const std::string& name, const std::string& text) const {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p;
  }

  /// A successful small run of the AR-8 wing into `out`; returns summary.json.
  nlohmann::json run_wing(const fs::path& out, const std::string& extra = "") const {
    const Result r = fastwake("run " + quote(kWing) + " --out " + quote(out) + kSmall + extra);
    EXPECT_EQ(r.code, 0) << r.err;
    if (r.code != 0 || !fs::exists(out / "summary.json")) return {};
    return nlohmann::json::parse(slurp(out / "summary.json"));
  }

  fs::path dir_;
};

// --- version, help, check ---------------------------------------------------------------------------

TEST_F(Cli, VersionMatchesTheProjectVersion) {
  const Result r = fastwake("--version");
  EXPECT_EQ(r.code, 0) << r.err;
  std::smatch m;
  const std::string cmake = slurp(kSource / "CMakeLists.txt");
  ASSERT_TRUE(std::regex_search(cmake, m, std::regex(R"(project\(FastWake VERSION ([0-9.]+))")));
  EXPECT_EQ(r.out, "fastwake " + m[1].str() + "\n");
}

TEST_F(Cli, HelpExitsZero) {
  Result r = fastwake("--help");
  EXPECT_EQ(r.code, 0);
  EXPECT_HAS(r.out, "run");
  EXPECT_HAS(r.out, "check");
  r = fastwake("run --help");
  EXPECT_EQ(r.code, 0);
  EXPECT_HAS(r.out, "--set");
}

TEST_F(Cli, CheckValidCase) {
  const Result r = fastwake("check " + quote(kWing));
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_HAS(r.out, "case is valid");
  EXPECT_HAS(r.out, "surface 'wing'");
  EXPECT_HAS(r.out, "bound panels in all");
}

TEST_F(Cli, CheckEveryShippedCase) {
  for (const auto& e : fs::recursive_directory_iterator(kSource / "cases")) {
    if (e.path().extension() != ".toml") continue;
    const Result r = fastwake("check " + quote(e.path()));
    EXPECT_EQ(r.code, 0) << e.path() << "\n" << r.err;
  }
}

TEST_F(Cli, CheckAppliesSetAndWritesNothing) {
  const Result r = fastwake("check " + quote(kWing) + " --set surface.0.chordwise_panels=3 --set surface[0].spanwise_panels=10", dir_);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_HAS(r.out, "3 x 10 panels");
  EXPECT_FALSE(fs::exists(dir_ / "results"));
}

// --- a run and its outputs ------------------------------------------------------------------------

TEST_F(Cli, RunWritesTheContractOutputs) {
  const fs::path out = dir_ / "out";
  const Result r = fastwake("run " + quote(kWing) + " --out " + quote(out) + kSmall +
                            " --set 'simulation.name=\"cli test\"' --set reference.area=8");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_HAS(r.out, "CL =");
  EXPECT_HAS(r.err, "fastwake: running 'cli test' -> " + out.string());

  // loads.csv: header, then one row (a steady case is a single step).
  const std::vector<std::string> loads = lines(slurp(out / "loads.csv"));
  ASSERT_EQ(loads.size(), 2u);
  EXPECT_EQ(loads[0].rfind("step,time,CFx,CFy,CFz,CMx,CMy,CMz,", 0), 0u) << loads[0];
  EXPECT_HAS(loads[0], "wing.CFx,wing.CFy,wing.CFz,wing.CMx,wing.CMy,wing.CMz");
  const std::vector<std::string> header = split(loads[0]), row = split(loads[1]);
  ASSERT_EQ(row.size(), header.size());
  EXPECT_EQ(header.size(), 14u);
  for (const std::string& v : row) EXPECT_TRUE(std::isfinite(std::stod(v))) << v;
  EXPECT_EQ(row[0], "0");
  // One surface: the group's columns repeat the total.
  for (size_t i = 2; i < 8; ++i) EXPECT_EQ(row[i], row[i + 6]) << header[i];

  // summary.json
  const nlohmann::json j = nlohmann::json::parse(slurp(out / "summary.json"));
  EXPECT_EQ(j.at("case"), "cli test");
  EXPECT_EQ(j.at("case_file"), kWing.string());
  EXPECT_EQ(j.at("steps"), 1);
  EXPECT_EQ(j.at("status"), "ok");
  EXPECT_GT(j.at("wall_time_s").get<double>(), 0.0);
  for (const char* k : {"wake_velocity", "convect", "assemble", "solve", "loads", "output"}) {
    ASSERT_TRUE(j.at("timing").contains(k)) << k;
    EXPECT_GE(j["timing"][k].get<double>(), 0.0) << k;
  }
  EXPECT_GT(j.at("wake_nodes").get<int>(), 0);
  EXPECT_GT(j.at("wake_segments").get<int>(), 0);
  EXPECT_EQ(j.at("bound_panels"), 12);
  EXPECT_EQ(j.at("evaluator").at("name"), "auto");
  const double CL = j.at("coefficients").at("final").at("total").at("CL").get<double>();
  EXPECT_GT(CL, 0.2);
  EXPECT_LT(CL, 0.6);
  EXPECT_EQ(j["coefficients"]["final"]["groups"]["wing"]["CL"].get<double>(), CL);
  EXPECT_TRUE(j["coefficients"].contains("average"));
  EXPECT_EQ(j.at("reference").at("area"), 8.0);
  // CFz in loads.csv is the same number as in summary.json (12 significant digits in the CSV).
  EXPECT_NEAR(std::stod(row[4]), j["coefficients"]["final"]["total"]["CFz"].get<double>(), 1e-11);

  // spanwise.csv: one row per spanwise strip, stations in (−1, 1) increasing, symmetric loading.
  const std::vector<std::string> span = lines(slurp(out / "spanwise.csv"));
  ASSERT_EQ(span.size(), 7u);
  EXPECT_EQ(span[0], "surface,r_over_R,cl,dCT_dr");
  std::vector<double> eta, cl;
  for (size_t i = 1; i < span.size(); ++i) {
    const std::vector<std::string> f = split(span[i]);
    ASSERT_EQ(f.size(), 4u);
    EXPECT_EQ(f[0], "wing");
    eta.push_back(std::stod(f[1]));
    cl.push_back(std::stod(f[2]));
    EXPECT_TRUE(std::isnan(std::stod(f[3]))) << "dCT_dr is nan for wings";
    EXPECT_GT(eta.back(), -1.0);
    EXPECT_LT(eta.back(), 1.0);
    EXPECT_GT(cl.back(), 0.0);
  }
  for (size_t i = 0; i < eta.size(); ++i) {
    if (i > 0) {
      EXPECT_GT(eta[i], eta[i - 1]);
    }
    EXPECT_NEAR(eta[i], -eta[eta.size() - 1 - i], 1e-9);
    EXPECT_NEAR(cl[i], cl[cl.size() - 1 - i], 1e-9);
  }
  EXPECT_GT(cl[cl.size() / 2], cl.front()) << "more lift at the root than at the tip";

  // vtk/: a .pvd named after the case file, whose entries all exist.
  const fs::path pvd = out / "vtk" / "ar8-alpha5.pvd";
  ASSERT_TRUE(fs::exists(pvd));
  const std::string text = slurp(pvd);
  EXPECT_HAS(text, "<VTKFile type=\"Collection\"");
  const std::regex entry(R"re(file="([^"]+)")re");
  int n = 0;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), entry); it != std::sregex_iterator(); ++it, ++n) {
    const fs::path vtp = out / "vtk" / (*it)[1].str();
    EXPECT_TRUE(fs::exists(vtp)) << vtp;
    EXPECT_HAS(slurp(vtp), "<VTKFile type=\"PolyData\"");
  }
  EXPECT_EQ(n, 2) << "the wing's surface and its wake";
}

TEST_F(Cli, GroupsGetTheirOwnColumns) {
  const fs::path c = write("two.toml", R"(
[reference]
area = 5
[[surface]]
name = "main"
group = "wing"
span = 4
chord = 1
alpha_deg = 4
chordwise_panels = 2
spanwise_panels = 6
[[surface]]
name = "tail"
group = "empennage"
span = 1.5
chord = 0.5
alpha_deg = 2
origin = [3, 0, 0]
chordwise_panels = 2
spanwise_panels = 4
)");
  const fs::path out = dir_ / "out";
  const Result r = fastwake("run " + quote(c) + " --out " + quote(out) + " --quiet");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out, "") << "--quiet prints nothing on success";
  EXPECT_EQ(r.err, "");
  const std::vector<std::string> header = split(lines(slurp(out / "loads.csv")).at(0));
  ASSERT_EQ(header.size(), 20u);
  EXPECT_EQ(header[8], "wing.CFx");
  EXPECT_EQ(header[14], "empennage.CFx");
  EXPECT_EQ(header[19], "empennage.CMz");
  const nlohmann::json j = nlohmann::json::parse(slurp(out / "summary.json"));
  const auto& f = j["coefficients"]["final"];
  EXPECT_NEAR(f["total"]["CL"].get<double>(), f["groups"]["wing"]["CL"].get<double>() +
                                                  f["groups"]["empennage"]["CL"].get<double>(), 1e-12);
  EXPECT_TRUE(f["surfaces"].contains("main"));
  EXPECT_TRUE(f["surfaces"].contains("tail"));
  EXPECT_EQ(lines(slurp(out / "spanwise.csv")).size(), 1u + 6u + 4u);
}

TEST_F(Cli, DefaultOutputFolderIsResultsSlashStem) {
  const Result r = fastwake("run " + quote(kWing) + kSmall + " --quiet", dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir_ / "results" / "ar8-alpha5" / "loads.csv"));
  EXPECT_TRUE(fs::exists(dir_ / "results" / "ar8-alpha5" / "summary.json"));
}

TEST_F(Cli, SetChangesTheResult) {
  const nlohmann::json a = run_wing(dir_ / "a");
  const nlohmann::json b = run_wing(dir_ / "b", " --set surface.0.spanwise_panels=12");
  ASSERT_FALSE(a.is_null() || b.is_null());
  EXPECT_EQ(a["bound_panels"], 12);
  EXPECT_EQ(b["bound_panels"], 24);
  const double cla = a["coefficients"]["final"]["total"]["CL"], clb = b["coefficients"]["final"]["total"]["CL"];
  EXPECT_GT(std::abs(cla - clb), 1e-4) << "a finer lattice gives a different CL";
  const nlohmann::json c = run_wing(dir_ / "c", " --set surface[0].alpha_deg=2.5");
  ASSERT_FALSE(c.is_null());
  EXPECT_NEAR(c["coefficients"]["final"]["total"]["CL"].get<double>(), 0.5 * cla, 0.02 * cla) << "CL ∝ α at small α";
}

TEST_F(Cli, ThreadCountDoesNotChangeTheResult) {
  const nlohmann::json one = run_wing(dir_ / "t1", " --threads 1 --set surface.0.spanwise_panels=16");
  const nlohmann::json two = run_wing(dir_ / "t2", " --threads 2 --set surface.0.spanwise_panels=16");
  ASSERT_FALSE(one.is_null() || two.is_null());
  EXPECT_EQ(one["threads"], 1);
  EXPECT_EQ(two["threads"], 2);
  for (const char* k : {"CL", "CD", "CMy"})
    EXPECT_NEAR(one["coefficients"]["final"]["total"][k].get<double>(),
                two["coefficients"]["final"]["total"][k].get<double>(), 1e-12)
        << k;
}

TEST_F(Cli, NewRunReplacesAllOldOutputs) {
  const fs::path out = dir_ / "out";
  ASSERT_FALSE(run_wing(out).is_null());
  // Leftovers of some earlier run: a probes.csv and a surface VTK file that this run will not write.
  std::ofstream(out / "probes.csv") << "x,y,z,u,v,w\n";
  std::ofstream(out / "vtk" / "old_surface_000000.vtp") << "stale";
  std::ofstream(out / "notes.txt") << "mine";
  ASSERT_FALSE(run_wing(out, " --set output.vtk=false").is_null());
  EXPECT_FALSE(fs::exists(out / "probes.csv"));
  EXPECT_FALSE(fs::exists(out / "vtk")) << "output.vtk = false: no vtk folder, not a stale one";
  EXPECT_TRUE(fs::exists(out / "notes.txt")) << "files that are not outputs are left alone";
}

// --- failures -------------------------------------------------------------------------------------

TEST_F(Cli, BadInputExitsTwoNamesFileLineKeyAndWritesNothing) {
  struct Bad {
    std::string name, toml, expected;
  };
  const std::string surface = "[[surface]]\nname = \"w\"\nspan = 4\n";
  for (const Bad& b : std::vector<Bad>{
           {"typo", surface + "chord = 1\nchrod = 1\n", ":5: unknown key 'surface[0].chrod'; did you mean 'chord'?"},
           {"type", surface + "chord = \"wide\"\n", ":4: key 'surface[0].chord': expected a number"},
           {"range", surface + "chord = 1\nchordwise_panels = 0\n", ":5: key 'surface[0].chordwise_panels'"},
           {"missing", surface, ":1: key 'surface[0].chord': missing required key"},
           {"malformed", surface + "chord = [1\n", "malformed TOML"},
           {"evaluator", "[solver]\nevaluator = \"multipole\"\n" + surface + "chord = 1\n", ":2: key 'solver.evaluator'"},
       }) {
    const fs::path c = write(b.name + ".toml", b.toml), out = dir_ / ("out-" + b.name);
    const Result r = fastwake("run " + quote(c) + " --out " + quote(out));
    EXPECT_EQ(r.code, 2) << b.name << "\n" << r.err;
    EXPECT_HAS(r.err, c.string()) << b.name;
    EXPECT_HAS(r.err, b.expected) << b.name;
    EXPECT_EQ(r.out, "") << b.name;
    EXPECT_FALSE(fs::exists(out / "loads.csv")) << b.name;
    EXPECT_FALSE(fs::exists(out / "summary.json")) << b.name;
  }
}

TEST_F(Cli, MissingCaseFileAndBadSetExitTwo) {
  Result r = fastwake("run " + quote(dir_ / "nope.toml") + " --out " + quote(dir_ / "out"));
  EXPECT_EQ(r.code, 2);
  EXPECT_HAS(r.err, (dir_ / "nope.toml").string());
  EXPECT_HAS(r.err, "no such file");
  r = fastwake("check " + quote(dir_ / "nope.toml"));
  EXPECT_EQ(r.code, 2);

  r = fastwake("run " + quote(kWing) + " --out " + quote(dir_ / "out") + " --set surface.0.chrod=2");
  EXPECT_EQ(r.code, 2);
  EXPECT_HAS(r.err, "--set surface.0.chrod=2: unknown key 'surface[0].chrod'; did you mean 'chord'?");
  r = fastwake("run " + quote(kWing) + " --out " + quote(dir_ / "out") + " --set surface.4.chord=2");
  EXPECT_EQ(r.code, 2);
  EXPECT_HAS(r.err, "index 4 out of range");
  r = fastwake("check " + quote(kWing) + " --set solver.evaluator=fast");
  EXPECT_EQ(r.code, 2);
  EXPECT_HAS(r.err, "--set solver.evaluator=fast: key 'solver.evaluator': expected one of");
  EXPECT_FALSE(fs::exists(dir_ / "out"));
}

TEST_F(Cli, BadCommandLineExitsTwo) {
  const std::string wing = quote(kWing);
  for (const std::string& args : std::vector<std::string>{"", "frobnicate", "run", "run " + wing + " --bogus",
                                                          "run " + wing + " --threads 0",
                                                          "run " + wing + " --threads many",
                                                          "check " + wing + " --out x", "--versio"}) {
    const Result r = fastwake(args, dir_);
    EXPECT_EQ(r.code, 2) << "fastwake " << args << "\n" << r.err;
    EXPECT_FALSE(r.err.empty()) << args;
  }
  EXPECT_FALSE(fs::exists(dir_ / "results"));
  EXPECT_HAS(fastwake("run " + quote(kWing) + " --threads 0").err, "--threads");
}

// Bad input is rejected before the output folder is touched: the results of the last good run stay
// as they were (a typo in a --set must not destroy an expensive run). Exit code 2 says that nothing
// ran; a run that starts clears the old outputs first, so nothing stale passes for its results.
TEST_F(Cli, BadInputKeepsThePreviousResults) {
  const fs::path out = dir_ / "out";
  ASSERT_FALSE(run_wing(out).is_null());
  const std::string summary = slurp(out / "summary.json"), loads = slurp(out / "loads.csv");
  const Result r = fastwake("run " + quote(kWing) + " --out " + quote(out) + " --set surface.0.chord=-1");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_HAS(r.err, "surface[0].chord");
  EXPECT_EQ(slurp(out / "summary.json"), summary);
  EXPECT_EQ(slurp(out / "loads.csv"), loads);
  EXPECT_TRUE(fs::exists(out / "vtk" / "ar8-alpha5.pvd"));
}

// A singular system (two coincident surfaces) becomes non-finite: exit 3, the message names the
// step, the outputs written so far are kept, and there is no summary.json that could pass for a result.
TEST_F(Cli, NonFiniteSolutionExitsThree) {
  const std::string s = "span = 4\nchord = 1\nalpha_deg = 5\nchordwise_panels = 2\nspanwise_panels = 4\n";
  // Two wings 10^-7 apart (coincident ones are refused by `check`, exit code 2).
  const fs::path c = write("coincident.toml", "[[surface]]\nname = \"a\"\n" + s + "[[surface]]\nname = \"b\"\norigin = [0, 0, 1e-7]\n" + s);
  const fs::path out = dir_ / "out";
  ASSERT_FALSE(run_wing(out).is_null());
  const Result r = fastwake("run " + quote(c) + " --out " + quote(out));
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_HAS(r.err, "step 0");
  EXPECT_TRUE(fs::exists(out / "loads.csv"));
  EXPECT_FALSE(fs::exists(out / "summary.json")) << "the previous run's summary is gone, none was written";
}

TEST_F(Cli, DivergingUnsteadyRunExitsThreeKeepingItsHistory) {
  // An absurd time step throws the wake to infinity after the first convection: the run must
  // stop with exit code 3 naming the step and the quantity, keep loads.csv (one row per step
  // done) and the VTK files, and write no summary.json.
  const fs::path out = dir_ / "out";
  const std::string imp = (fs::path(FASTWAKE_SOURCE_DIR) / "cases/wing/impulsive-ar4.toml").string();
  const Result r = fastwake("run " + quote(imp) + " --out " + quote(out) +
                            " --set simulation.dt=1e300 --set simulation.steps=6 --set output.every=1");
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_HAS(r.err, "step ");
  EXPECT_HAS(r.err, "non-finite");
  ASSERT_TRUE(fs::exists(out / "loads.csv"));
  const std::string loads = slurp(out / "loads.csv");
  EXPECT_GE(std::count(loads.begin(), loads.end(), '\n'), 3) << loads;
  EXPECT_TRUE(fs::exists(out / "vtk" / "impulsive-ar4.pvd"));
  EXPECT_FALSE(fs::exists(out / "summary.json"));
}

TEST_F(Cli, UnsteadyRunReportsTimingWakeSizeAndRotorCoefficients) {
  const fs::path out = dir_ / "rotor";
  const std::string ct = (fs::path(FASTWAKE_SOURCE_DIR) / "cases/caradonna-tung/collective-8.toml").string();
  const Result r = fastwake("run " + quote(ct) + " --out " + quote(out) +
                            " --set simulation.revolutions=0.5 --set surface.0.spanwise_panels=5"
                            " --set surface.0.chordwise_panels=2 --set output.vtk=false");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_HAS(r.out, "CT = ");
  EXPECT_HAS(r.err, "rev ");
  EXPECT_HAS(r.err, "wake nodes");
  EXPECT_HAS(r.err, "ETA");
  const nlohmann::json j = nlohmann::json::parse(slurp(out / "summary.json"));
  EXPECT_EQ(j["steps"], 18);
  EXPECT_EQ(j["wake_nodes"], 2 * 19 * 6);  // 2 blades × (18 rows + 1) × 6 trailing-edge nodes
  for (const char* k : {"wake_velocity", "convect", "assemble", "solve", "loads", "output"})
    EXPECT_TRUE(j["timing"].contains(k)) << k;
  EXPECT_GT(j["coefficients"]["average"]["groups"]["rotor"]["CT"].get<double>(), 0.0);
  const std::string header = slurp(out / "loads.csv").substr(0, 200);
  EXPECT_HAS(header, "rotor.CT,rotor.CQ");
  const std::string span = slurp(out / "spanwise.csv");
  EXPECT_HAS(span, "rotor.blade0,");
  EXPECT_HAS(span, "rotor.blade1,");
}

// solver.fmm.wake_tolerance reaches summary.json with the order it picks, and the error watch on
// the wake nodes measures an error below it.
TEST_F(Cli, WakeToleranceIsReportedAndMet) {
  const fs::path out = dir_ / "wtol";
  const std::string ct = (fs::path(FASTWAKE_SOURCE_DIR) / "cases/caradonna-tung/collective-8.toml").string();
  const Result r = fastwake("run " + quote(ct) + " --out " + quote(out) +
                            " --set simulation.revolutions=1 --set surface.0.spanwise_panels=5"
                            " --set surface.0.chordwise_panels=2 --set output.vtk=false --set solver.evaluator=fmm"
                            " --set solver.fmm.wake_tolerance=1e-2 --set solver.fmm.verify_every=6");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(slurp(out / "summary.json"));
  EXPECT_DOUBLE_EQ(j["evaluator"]["tolerance"].get<double>(), 1e-6);
  EXPECT_DOUBLE_EQ(j["evaluator"]["wake_tolerance"].get<double>(), 1e-2);
  EXPECT_EQ(j["evaluator"]["wake_order"], 2);  // kLowestOrder at θ = 0.5
  EXPECT_EQ(j["evaluator"]["verify_count"], 6);
  EXPECT_LT(j["evaluator"]["verify_max_rel_l2"].get<double>(), 1e-2);
}

// The shipped core-growth case: summary.json reports the growth, and the wake VTK files carry each
// ring's core radius, sqrt(rc0² + 4·α·δ·ν·τ) at the age τ = (r + 1/2)·dt of its trailing sides.
TEST_F(Cli, CoreGrowthCaseReportsTheRateAndWritesWakeCoreRadii) {
  const fs::path out = dir_ / "grow";
  const std::string cg = (fs::path(FASTWAKE_SOURCE_DIR) / "cases/caradonna-tung/core-growth.toml").string();
  const Result r = fastwake("run " + quote(cg) + " --out " + quote(out) +
                            " --set simulation.revolutions=0.1667 --set surface.0.spanwise_panels=3"
                            " --set surface.0.chordwise_panels=2 --set output.every=6 --set output.vtk_format=ascii");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(slurp(out / "summary.json"));
  // ν and δ as the case file sets them; α = 1.25643…, the root of e^α = 1 + 2α (Lamb–Oseen peak swirl).
  const double nu = 1.46e-5, delta = 20.0, rate = 4 * 1.2564312086261697 * delta * nu;
  EXPECT_EQ(j["evaluator"]["core_growth"], "diffusion");
  EXPECT_DOUBLE_EQ(j["evaluator"]["kinematic_viscosity"].get<double>(), nu);
  EXPECT_DOUBLE_EQ(j["evaluator"]["core_growth_factor"].get<double>(), delta);
  EXPECT_NEAR(j["evaluator"]["core_growth_rate"].get<double>(), rate, 1e-15);
  const std::string vtp = slurp(out / "vtk" / "rotor.blade0_wake_000006.vtp");
  const size_t at = vtp.find("Name=\"rc\"");
  ASSERT_NE(at, std::string::npos) << "no rc array in the wake file";
  // Rings in row order, 3 per row (4 trailing-edge nodes): the first is half a step old, the last
  // (row 5) five and a half.
  std::istringstream values(vtp.substr(vtp.find('>', at) + 1));
  std::vector<double> rc;
  for (double x; rc.size() < 18 && values >> x;) rc.push_back(x);
  ASSERT_EQ(rc.size(), 18u);
  const double rc0 = 0.005715, dt = 10.0 / (1250.0 * 6.0);  // 10° per step at 1250 rpm
  EXPECT_NEAR(rc.front(), std::sqrt(rc0 * rc0 + rate * 0.5 * dt), 1e-9);
  EXPECT_NEAR(rc.back(), std::sqrt(rc0 * rc0 + rate * 5.5 * dt), 1e-9);
  EXPECT_GT(rc.back(), rc.front());
}

TEST_F(Cli, NearlySingularSystemIsRejectedNotSolved) {
  // Two 4 × 8 wings 10^-7 apart: the LU does not break down exactly but the result would be
  // garbage; the condition check stops the run with exit code 3. (Coincident wings are refused
  // before any work, exit code 2.)
  const std::string s = "span = 4\nchord = 1\nalpha_deg = 5\nchordwise_panels = 4\nspanwise_panels = 8\n";
  const fs::path c = write("twins.toml", "[[surface]]\nname = \"a\"\n" + s + "[[surface]]\nname = \"b\"\norigin = [0, 0, 1e-7]\n" + s);
  const Result r = fastwake("run " + quote(c) + " --out " + quote(dir_ / "out"));
  EXPECT_EQ(r.code, 3) << r.err << r.out;
  EXPECT_HAS(r.err, "singular");
}

}  // namespace

namespace {

TEST_F(Cli, MalformedPolarIsRejectedByCheckWithFileLineAndColumn) {
  const std::string rotor =
      "[simulation]\ntype = \"unsteady\"\nrevolutions = 1\n[[surface]]\nname = \"r\"\ngenerator = \"rotor\"\n"
      "radius = 1.0\nchord = 0.1\ncollective_deg = 8\nomega = 1\nsection_polar = \"p.csv\"\n";
  const fs::path c = write("rotor.toml", rotor);
  struct Bad {
    std::string polar, message;
  };
  for (const Bad& b : std::vector<Bad>{
           {"alpha_deg,cl\n0,0\n5,0.5\n", "p.csv:1: the header has no column 'cd'"},
           {"# comment\nalpha_deg,cl,cd\n0,0,0.01\n5,0.5,0.01\n4,0.6,0.01\n",
            "p.csv:5: column 1 ('alpha_deg'): the angles must increase strictly"},
           {"alpha_deg,cl,cd\n0,0,0.01\n5,nan,0.01\n", "p.csv:3: column 2 ('cl'): expected a finite number, got 'nan'"},
           {"alpha_deg,cd,cl\n0,0.01,0\n5,0.01\n", "p.csv:3: expected 3 columns as in the header, got 2"},
           {"alpha_deg,cl,cd\n0,0,-0.01\n5,0.5,0.01\n", "p.csv:2: column 3 ('cd'): expected cd >= 0"},
           {"alpha_deg,cl,cd,re\n0,0,0.01,1e6\n5,0.5,0.01,1e6\n0,0,0.01,5e5\n5,0.5,0.01,5e5\n",
            "p.csv:4: column 4 ('re'): the Reynolds numbers' tables must follow each other in increasing Re"},
           {"alpha_deg,cl,cd,re\n0,0,0.01,0\n5,0.5,0.01,0\n", "p.csv:2: column 4 ('re'): expected a Reynolds number > 0"},
           {"alpha_deg,cl,cd,re\n0,0,0.01,1e6\n5,0.5,0.01,1e6\n0,0,0.01,2e6\n",
            "p.csv: expected at least two rows of alpha_deg, cl, cd at Re = 2000000.000000 (from line 4)"},
       }) {
    write("p.csv", b.polar);
    const Result r = fastwake("check " + quote(c));
    EXPECT_EQ(r.code, 2) << b.polar;
    EXPECT_HAS(r.err, "rotor.toml:11: key 'surface[0].section_polar': ");
    EXPECT_HAS(r.err, b.message);
  }
  write("p.csv", "alpha_deg,cl,cd,cm\n-5,-0.5,0.01,0\n5,0.5,0.01,0\n");
  EXPECT_EQ(fastwake("check " + quote(c)).code, 0);
}

}  // namespace
