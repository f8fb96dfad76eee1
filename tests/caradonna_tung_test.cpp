// Full-simulation validation: the Caradonna–Tung model rotor in hover against the measured
// thrust coefficient. Caradonna, F. X. & Tung, C. (1981), "Experimental and analytical studies
// of a model helicopter rotor in hover", NASA TM-81232: collective 8°, 1250 rpm, CT = 0.00459.
//
// The committed case runs 9 revolutions (thesis §5.5) and averages the last two; measured with
// FastWake (README): CT = 0.004729, +3.0 % (AVX-512 kernel; 0.004791 with the portable one: the
// free wake amplifies last-bit differences). To keep CI fast this test runs 4 revolutions and
// averages revolutions 3–4, after checking that the run has settled: the per-revolution means of
// revolutions 3 and 4 agree within 3 % (in the 9-revolution run, revolutions 2–9 all lie within
// 0.00464–0.00485).
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "solvers/run.hpp"

namespace fastwake {
namespace {

std::vector<double> column(const std::filesystem::path& csv, const std::string& name) {
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  std::stringstream hs(line);
  std::string h;
  int idx = -1, i = 0;
  while (std::getline(hs, h, ',')) {
    if (h == name) idx = i;
    ++i;
  }
  std::vector<double> out;
  if (idx < 0) return out;
  while (std::getline(in, line)) {
    std::stringstream ls(line);
    std::string v;
    for (int k = 0; k <= idx; ++k) std::getline(ls, v, ',');
    out.push_back(std::stod(v));
  }
  return out;
}

TEST(CaradonnaTung, Collective8ThrustWithinTenPercentOfMeasurement) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "fastwake_ct8_test";
  std::filesystem::remove_all(dir);
  const CaseSpec c = read_case(std::filesystem::path(FASTWAKE_SOURCE_DIR) / "cases/caradonna-tung/collective-8.toml",
                               {"simulation.revolutions=4", "output.vtk=false"});
  RunOptions opt;
  opt.out_dir = dir;
  opt.quiet = true;
  const RunReport r = run_case(c, opt);
  ASSERT_EQ(r.steps, 144);
  ASSERT_EQ(r.window_steps, 72);
  ASSERT_EQ(r.groups_average.size(), 1u);
  const double ct = r.groups_average[0].CT;
  const double measured = 0.00459;  // Caradonna & Tung (1981), 8°, 1250 rpm
  std::printf("CT averaged over revolutions 3-4: %.6f (measured %.5f, %+.1f %%)\n", ct, measured,
              100 * (ct / measured - 1));
  EXPECT_NEAR(ct, measured, 0.10 * measured);

  const std::vector<double> hist = column(dir / "loads.csv", "rotor.CT");
  ASSERT_EQ(hist.size(), 145u);
  auto rev_mean = [&](int rev) {  // revolution 1 = steps 1…36
    double s = 0;
    for (int k = 1 + (rev - 1) * 36; k <= rev * 36; ++k) s += hist[static_cast<size_t>(k)];
    return s / 36;
  };
  EXPECT_NEAR(rev_mean(4), rev_mean(3), 0.03 * rev_mean(3)) << "the shortened run has settled";
  EXPECT_GT(rev_mean(1), 1.2 * rev_mean(4)) << "the starting transient (no wake below the disc yet) is visible";

  std::ifstream js(dir / "summary.json");
  const nlohmann::json j = nlohmann::json::parse(js);
  EXPECT_EQ(j["steps"], 144);
  EXPECT_GT(j["wake_nodes"].get<int>(), 4000);
  EXPECT_GT(j["timing"]["wake_velocity"].get<double>(), 0.0);
  EXPECT_EQ(j["solver"]["factorizations"], 1) << "an isolated rotor is one rigid body: one LU";
  EXPECT_NEAR(j["coefficients"]["average"]["groups"]["rotor"]["CT"].get<double>(), ct, 1e-12);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace fastwake
