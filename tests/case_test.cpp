// fastwake::read_case: the case-file schema of docs/case-file.md, its defaults, its error
// messages (file, line, dotted key, what was expected, "did you mean") and the --set overrides.
#include <gtest/gtest.h>

#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include "core/case.hpp"
#include "solvers/study.hpp"

namespace fs = std::filesystem;
using fastwake::CaseSpec;
using fastwake::InputError;
using fastwake::read_case;
using fastwake::CoreGrowth;
using fastwake::EvaluatorKind;
using fastwake::Generator;
using fastwake::LinearSolverKind;

// Substring checks that print the whole message on failure (plain GoogleTest, no gmock).
#define EXPECT_HAS(text, part)                                                                 \
  EXPECT_NE(std::string(text).find(part), std::string::npos)                                   \
      << "message:  " << (text) << "\nexpected: ... " << (part) << " ...\n"
#define EXPECT_LACKS(text, part)                                                               \
  EXPECT_EQ(std::string(text).find(part), std::string::npos)                                   \
      << "message:  " << (text) << "\nshould not contain: " << (part) << "\n"

namespace {

/// A fresh folder under the system temp directory, removed at the end of each test.
class CaseFile : public ::testing::Test {
 protected:
  void SetUp() override {
    static std::atomic<int> counter{0};
    std::random_device rd;
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("fastwake_case_test_" + std::to_string(::getpid()) + "_" +
                                        std::to_string(rd()) + "_" + std::to_string(counter++) + "_" + info->name());
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  fs::path write(const std::string& name, const std::string& text) const {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p;
  }

  /// The InputError message of read_case (fails the test if it does not throw one).
  static std::string error_of(const fs::path& file, const std::vector<std::string>& overrides = {}) {
    try {
      read_case(file, overrides);
    } catch (const InputError& e) {
      return e.what();
    } catch (const std::exception& e) {
      ADD_FAILURE() << "expected InputError, got another exception: " << e.what();
      return {};
    }
    ADD_FAILURE() << "expected InputError, read_case accepted " << file;
    return {};
  }

  fs::path dir_;
};

// A complete wing; line numbers matter to the tests below (line 1 is "[simulation]").
const std::string kWing =
    "[simulation]\n"                  // 1
    "name = \"test wing\"\n"          // 2
    "type = \"steady\"\n"             // 3
    "\n"                              // 4
    "[freestream]\n"                  // 5
    "velocity = [10.0, 0.0, 1.0]\n"   // 6
    "density = 1.225\n"               // 7
    "\n"                              // 8
    "[reference]\n"                   // 9
    "area = 8.0\n"                    // 10
    "length = 1.0\n"                  // 11
    "point = [0.25, 0, 0]\n"          // 12
    "\n"                              // 13
    "[[surface]]\n"                   // 14
    "name = \"wing\"\n"               // 15
    "span = 8.0\n"                    // 16
    "chord = 1.0\n"                   // 17
    "alpha_deg = 5.0\n"               // 18
    "chordwise_panels = 6\n"          // 19
    "spanwise_panels = 20\n";         // 20

/// ":<line>:" as the messages print it (built piecewise: GCC 12 warns falsely on ":" + to_string).
std::string at_line(int line) {
  std::string s(":");
  s += std::to_string(line);
  s += ':';
  return s;
}

/// kWing with line `line` (1-based) replaced by `text`.
std::string replace_line(const std::string& src, int line, const std::string& text) {
  std::string out;
  size_t pos = 0;
  for (int l = 1; pos <= src.size(); ++l) {
    const size_t end = src.find('\n', pos);
    const std::string cur = src.substr(pos, end == std::string::npos ? std::string::npos : end - pos);
    out += (l == line ? text : cur);
    if (end == std::string::npos) break;
    out += '\n';
    pos = end + 1;
  }
  return out;
}

// --- valid cases, values and defaults -------------------------------------------------------------

TEST_F(CaseFile, ValidCaseHasTheFileValuesAndTheDocumentedDefaults) {
  const fs::path f = write("wing.toml", kWing);
  const CaseSpec c = read_case(f);
  EXPECT_EQ(c.file, f);
  EXPECT_EQ(c.name, "test wing");
  EXPECT_EQ(c.type, fastwake::SimulationType::Steady);
  EXPECT_EQ(c.freestream, fastwake::Vec3(10, 0, 1));
  EXPECT_DOUBLE_EQ(c.density, 1.225);
  ASSERT_TRUE(c.ref_area && c.ref_length);
  EXPECT_DOUBLE_EQ(*c.ref_area, 8.0);
  EXPECT_DOUBLE_EQ(*c.ref_length, 1.0);
  EXPECT_FALSE(c.ref_velocity) << "not in the file: resolved later to |freestream.velocity|";
  EXPECT_EQ(c.ref_point, fastwake::Vec3(0.25, 0, 0));
  // [solver], [wake], [output] absent: defaults.
  EXPECT_EQ(c.lattice, fastwake::LatticePlacement::QuarterChord);
  EXPECT_EQ(c.evaluator, EvaluatorKind::Auto);
  EXPECT_EQ(c.linear, LinearSolverKind::Lu);
  EXPECT_EQ(c.kernel.model, fastwake::CoreModel::Vatistas);
  EXPECT_EQ(c.kernel.vatistas_n, 2);
  EXPECT_EQ(c.core_radius, 0.0);
  EXPECT_FALSE(c.wake_length);
  EXPECT_TRUE(c.vtk);
  EXPECT_EQ(c.vtk_every, 1);

  ASSERT_EQ(c.surfaces.size(), 1u);
  const fastwake::SurfaceSpec& s = c.surfaces[0];
  EXPECT_EQ(s.name, "wing");
  EXPECT_EQ(s.group, "wing") << "group defaults to the surface name";
  EXPECT_EQ(s.generator, Generator::FlatPlate);
  EXPECT_DOUBLE_EQ(s.plate.span, 8.0);
  EXPECT_DOUBLE_EQ(s.plate.chord, 1.0);
  EXPECT_DOUBLE_EQ(s.plate.alpha_deg, 5.0);
  EXPECT_EQ(s.plate.sweep_deg, 0.0);
  EXPECT_EQ(s.plate.dihedral_deg, 0.0);
  EXPECT_EQ(s.plate.chordwise_panels, 6);
  EXPECT_EQ(s.plate.spanwise_panels, 20);
  EXPECT_EQ(s.plate.chordwise_spacing, fastwake::Spacing::Uniform);
  EXPECT_EQ(s.plate.spanwise_spacing, fastwake::Spacing::Cosine);
  EXPECT_EQ(s.plate.origin, fastwake::Vec3::Zero());
}

TEST_F(CaseFile, MinimalCaseNeedsOnlySpanAndChord) {
  const CaseSpec c = read_case(write("minimal.toml", "[[surface]]\nspan = 2\nchord = 0.5\n"));
  EXPECT_EQ(c.name, "minimal") << "simulation.name defaults to the file stem";
  EXPECT_EQ(c.freestream, fastwake::Vec3(1, 0, 0));
  EXPECT_EQ(c.density, 1.0);
  EXPECT_FALSE(c.ref_velocity);
  EXPECT_FALSE(c.ref_area);
  EXPECT_FALSE(c.ref_length);
  EXPECT_EQ(c.ref_point, fastwake::Vec3::Zero());
  ASSERT_EQ(c.surfaces.size(), 1u);
  EXPECT_EQ(c.surfaces[0].name, "surface0") << "surface names default to surface<index>";
  EXPECT_EQ(c.surfaces[0].group, "surface0");
  EXPECT_EQ(c.surfaces[0].plate.chordwise_panels, 4);
  EXPECT_EQ(c.surfaces[0].plate.spanwise_panels, 8);
  EXPECT_EQ(c.surfaces[0].plate.alpha_deg, 0.0);
  EXPECT_EQ(c.surfaces[0].plate.spanwise_spacing, fastwake::Spacing::Cosine);
}

TEST_F(CaseFile, EveryKeyIsRead) {
  const CaseSpec c = read_case(write("all.toml", R"(
[simulation]
name = "all keys"
type = "steady"
[freestream]
velocity = [0, 2, 0]
density = 0.5
[reference]
velocity = 3
area = 4
length = 0.25
point = [1, 2, 3]
[solver]
lattice = "mesh"
evaluator = "direct"
linear = "lu"
core_model = "rankine"
vatistas_n = 3
core_radius = 0.01
[wake]
length = 50
[output]
vtk = false
every = 5
[[surface]]
name = "left"
group = "wing"
generator = "flat-plate"
span = 3
chord = 0.5
alpha_deg = -4
sweep_deg = 30
dihedral_deg = 5
chordwise_panels = 3
spanwise_panels = 7
chordwise_spacing = "cosine"
spanwise_spacing = "uniform"
origin = [0, -2, 0.5]
[[surface]]
name = "tail"
span = 1
chord = 0.25
chordwise_panels = 2.0   # a whole number written as a float is accepted
)"));
  EXPECT_EQ(c.name, "all keys");
  EXPECT_EQ(c.freestream, fastwake::Vec3(0, 2, 0));
  EXPECT_EQ(c.density, 0.5);
  EXPECT_EQ(*c.ref_velocity, 3.0);
  EXPECT_EQ(*c.ref_area, 4.0);
  EXPECT_EQ(*c.ref_length, 0.25);
  EXPECT_EQ(c.ref_point, fastwake::Vec3(1, 2, 3));
  EXPECT_EQ(c.lattice, fastwake::LatticePlacement::MeshCoincident);
  EXPECT_EQ(c.kernel.model, fastwake::CoreModel::Rankine);
  EXPECT_EQ(c.kernel.vatistas_n, 3);
  EXPECT_EQ(c.core_radius, 0.01);
  EXPECT_EQ(*c.wake_length, 50.0);
  EXPECT_FALSE(c.vtk);
  EXPECT_EQ(c.vtk_every, 5);
  ASSERT_EQ(c.surfaces.size(), 2u);
  const auto& p = c.surfaces[0].plate;
  EXPECT_EQ(c.surfaces[0].group, "wing");
  EXPECT_EQ(p.span, 3.0);
  EXPECT_EQ(p.chord, 0.5);
  EXPECT_EQ(p.alpha_deg, -4.0);
  EXPECT_EQ(p.sweep_deg, 30.0);
  EXPECT_EQ(p.dihedral_deg, 5.0);
  EXPECT_EQ(p.chordwise_panels, 3);
  EXPECT_EQ(p.spanwise_panels, 7);
  EXPECT_EQ(p.chordwise_spacing, fastwake::Spacing::Cosine);
  EXPECT_EQ(p.spanwise_spacing, fastwake::Spacing::Uniform);
  EXPECT_EQ(p.origin, fastwake::Vec3(0, -2, 0.5));
  EXPECT_EQ(c.surfaces[1].name, "tail");
  EXPECT_EQ(c.surfaces[1].group, "tail");
  EXPECT_EQ(c.surfaces[1].plate.chordwise_panels, 2);
}

TEST_F(CaseFile, CoreModels) {
  for (const auto& [text, model] : std::vector<std::pair<std::string, fastwake::CoreModel>>{
           {"none", fastwake::CoreModel::Singular},
           {"vatistas", fastwake::CoreModel::Vatistas},
           {"rankine", fastwake::CoreModel::Rankine},
           {"cutoff", fastwake::CoreModel::CutOff}}) {
    const CaseSpec c = read_case(write("core.toml", kWing), {"solver.core_model=" + text});
    EXPECT_EQ(c.kernel.model, model) << text;
  }
}

TEST_F(CaseFile, ShippedCasesAndStudiesAreValid) {
  int cases = 0, studies = 0;
  for (const auto& e : fs::recursive_directory_iterator(fs::path(FASTWAKE_SOURCE_DIR) / "cases")) {
    if (e.path().extension() != ".toml") continue;
    std::ifstream in(e.path());
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (text.find("\n[study]\n") != std::string::npos) {
      ++studies;  // a study file: every member's case is read with its overrides
      EXPECT_NO_THROW(fastwake::read_study(e.path())) << e.path();
    } else {
      ++cases;
      EXPECT_NO_THROW(read_case(e.path())) << e.path();
    }
  }
  EXPECT_GE(cases, 2);
  EXPECT_GE(studies, 3);
}

// --- unknown keys ----------------------------------------------------------------------------------

TEST_F(CaseFile, MisspelledKeyNamesFileLineKeyAndSuggestion) {
  const fs::path f = write("typo.toml", replace_line(kWing, 17, "chrod = 1.0"));
  const std::string m = error_of(f);
  EXPECT_HAS(m, (f.string() + ":17:"));
  EXPECT_HAS(m, ("unknown key 'surface[0].chrod'"));
  EXPECT_HAS(m, ("did you mean 'chord'"));
  EXPECT_HAS(m, ("(required key 'chord' is missing)"));
}

TEST_F(CaseFile, MisspelledRequiredKeyReadBeforeItsNeighbours) {
  // "spam" is closer to the required "span" than to anything else; the keys after it are read later.
  const fs::path f = write("spam.toml", replace_line(kWing, 16, "spam = 8.0"));
  const std::string m = error_of(f);
  EXPECT_HAS(m, (f.string() + ":16: unknown key 'surface[0].spam'; did you mean 'span'?"));
}

TEST_F(CaseFile, MisspelledSurfaceArray) {
  const fs::path f = write("surfaces.toml", "[[surfaces]]\nspan = 1\nchord = 1\n");
  const std::string m = error_of(f);
  EXPECT_HAS(m, (f.string() + ":1: unknown key 'surfaces'; did you mean 'surface'?"));
}

TEST_F(CaseFile, UnknownKeyBesideAllRequiredKeys) {
  const fs::path f = write("typo.toml", kWing + "sweep_degs = 10\n");
  const std::string m = error_of(f);
  EXPECT_HAS(m, (f.string() + ":21:"));
  EXPECT_HAS(m, ("unknown key 'surface[0].sweep_degs'"));
  EXPECT_HAS(m, ("did you mean 'sweep_deg'"));
  EXPECT_HAS(m, ("known keys here:")) << "lists what is allowed";
}

TEST_F(CaseFile, UnknownTableAndUnrelatedKey) {
  const fs::path f = write("table.toml", kWing + "[solvr]\nevaluator = \"direct\"\n");
  std::string m = error_of(f);
  EXPECT_HAS(m, (f.string() + ":21:"));
  EXPECT_HAS(m, ("unknown key 'solvr'"));
  EXPECT_HAS(m, ("did you mean 'solver'"));

  m = error_of(write("unrelated.toml", replace_line(kWing, 7, "banana = 3")));
  EXPECT_HAS(m, (":7:"));
  EXPECT_HAS(m, ("unknown key 'freestream.banana'"));
  EXPECT_LACKS(m, ("did you mean")) << "no suggestion when nothing is close";
  EXPECT_HAS(m, ("known keys here: advance_ratio climb_ratio density kinematic_viscosity velocity"));
}

// --- wrong types -----------------------------------------------------------------------------------

TEST_F(CaseFile, WrongTypeNamesKeyExpectedTypeAndLine) {
  const fs::path f = write("type.toml", replace_line(kWing, 16, "span = \"wide\""));
  const std::string m = error_of(f);
  EXPECT_HAS(m, (f.string() + ":16:"));
  EXPECT_HAS(m, ("'surface[0].span'"));
  EXPECT_HAS(m, ("expected a number, got a string (\"wide\")"));
}

TEST_F(CaseFile, WrongTypesOfEveryKind) {
  struct Case {
    int line;
    std::string text, key, expected;
  };
  for (const Case& k : std::vector<Case>{
           {19, "chordwise_panels = 2.5", "surface[0].chordwise_panels", "expected an integer, got a number (2.5)"},
           {19, "chordwise_panels = \"4\"", "surface[0].chordwise_panels", "expected an integer, got a string"},
           {15, "name = 3", "surface[0].name", "expected a string, got an integer (3)"},
           {6, "velocity = [1, 0]", "freestream.velocity", "expected an array of 3 numbers, got an array of 2"},
           {6, "velocity = 1", "freestream.velocity", "expected an array of 3 numbers, got an integer"},
           {6, "velocity = [1, \"0\", 0]", "freestream.velocity", "element 1 is a string"},
       }) {
    const fs::path f = write("types.toml", replace_line(kWing, k.line, k.text));
    const std::string m = error_of(f);
    EXPECT_HAS(m, (at_line(k.line))) << k.text;
    EXPECT_HAS(m, ("'" + k.key + "'")) << k.text;
    EXPECT_HAS(m, (k.expected)) << k.text;
  }
  std::string m = error_of(write("bool.toml", kWing + "[output]\nvtk = \"yes\"\n"));
  EXPECT_HAS(m, (":22:"));
  EXPECT_HAS(m, ("'output.vtk': expected true or false, got a string (\"yes\")"));
  m = error_of(write("table.toml", "freestream = 3\n[[surface]]\nspan = 1\nchord = 1\n"));
  EXPECT_HAS(m, (":1:"));
  EXPECT_HAS(m, ("'freestream': expected a table, got an integer"));
}

// --- out of range ----------------------------------------------------------------------------------

TEST_F(CaseFile, OutOfRangeValues) {
  struct Case {
    int line;
    std::string text, key, expected;
  };
  for (const Case& k : std::vector<Case>{
           {19, "chordwise_panels = 0", "surface[0].chordwise_panels", "expected an integer in [1, 10000], got 0"},
           {20, "spanwise_panels = -3", "surface[0].spanwise_panels", "expected an integer in [1, 100000], got -3"},
           {7, "density = -1", "freestream.density", "expected a positive density, got -1"},
           {7, "density = 0", "freestream.density", "expected a positive density, got 0"},
           {7, "density = nan", "freestream.density", "expected a positive density"},
           {18, "alpha_deg = 95", "surface[0].alpha_deg", "expected an angle in (-90, 90) degrees, got 95"},
           {18, "alpha_deg = -90", "surface[0].alpha_deg", "expected an angle in (-90, 90) degrees, got -90"},
           {16, "span = 0", "surface[0].span", "expected a positive length, got 0"},
           {17, "chord = -1.5", "surface[0].chord", "expected a positive length, got -1.5"},
           {10, "area = 0", "reference.area", "expected a positive area"},
           {6, "velocity = [0, 0, 0]", "freestream.velocity", "a steady case needs a non-zero free stream"},
           {6, "velocity = [1, 0, inf]", "freestream.velocity", "expected finite numbers"},
       }) {
    const fs::path f = write("range.toml", replace_line(kWing, k.line, k.text));
    const std::string m = error_of(f);
    EXPECT_HAS(m, (f.string() + at_line(k.line))) << k.text;
    EXPECT_HAS(m, ("'" + k.key + "'")) << k.text;
    EXPECT_HAS(m, (k.expected)) << k.text;
  }
  std::string m = error_of(write("core.toml", kWing + "[solver]\ncore_radius = -0.1\nvatistas_n = 2\n"));
  EXPECT_HAS(m, (":22:"));
  EXPECT_HAS(m, ("'solver.core_radius': expected a non-negative length, got -0.1"));
  m = error_of(write("n.toml", kWing + "[solver]\nvatistas_n = 0\n"));
  EXPECT_HAS(m, ("'solver.vatistas_n': expected an integer in [1, 16], got 0"));
  m = error_of(write("every.toml", kWing + "[output]\nevery = 0\n"));
  EXPECT_HAS(m, ("'output.every': expected an integer in [1, "));
  m = error_of(write("wake.toml", kWing + "[wake]\nlength = -5\n"));
  EXPECT_HAS(m, ("'wake.length': expected a positive length, got -5"));
}

TEST_F(CaseFile, BadChoiceListsTheAllowedValuesAndSuggests) {
  const fs::path f = write("choice.toml", kWing + "[solver]\nlattice = \"quarterchord\"\n");
  const std::string m = error_of(f);
  EXPECT_HAS(m, (f.string() + ":22:"));
  EXPECT_HAS(m, ("'solver.lattice': expected one of \"quarter-chord\", \"mesh\""));
  EXPECT_HAS(m, ("did you mean 'quarter-chord'"));
  EXPECT_HAS(error_of(write("spacing.toml", kWing + "spanwise_spacing = \"cos\"\n")),
              ("'surface[0].spanwise_spacing': expected one of \"uniform\", \"cosine\""));
  EXPECT_HAS(error_of(write("gen.toml", kWing + "generator = \"ellipsoid\"\n")),
              ("'surface[0].generator': expected one of \"flat-plate\""));
  EXPECT_HAS(error_of(write("type.toml", replace_line(kWing, 3, "type = \"transient\""))),
              ("'simulation.type': expected one of \"steady\", \"unsteady\""));
  // An unsteady case needs its length.
  EXPECT_HAS(error_of(write("steps.toml", replace_line(kWing, 3, "type = \"unsteady\""))),
              ("'simulation.steps': missing required key"));
}

TEST_F(CaseFile, EvaluatorChoicesAndTheirAccuracyTable) {
  EXPECT_EQ(read_case(write("eval.toml", kWing + "[solver]\nevaluator = \"fmm\"\n")).evaluator, EvaluatorKind::Fmm);
  EXPECT_EQ(read_case(write("eval.toml", kWing), {"solver.evaluator=direct"}).evaluator, EvaluatorKind::Direct);
  const fs::path f = write("eval.toml", kWing + "[solver]\nevaluator = \"fmn\"\n");
  const std::string m = error_of(f);
  EXPECT_HAS(m, (f.string() + ":22:"));
  EXPECT_HAS(m, ("'solver.evaluator'"));
  EXPECT_HAS(m, ("expected one of \"direct\", \"treecode\", \"fmm\", \"auto\", got \"fmn\"; did you mean 'fmm'?"));
  // The treecode with its accuracy table.
  const CaseSpec c = read_case(write("tree.toml", kWing + "[solver]\nevaluator = \"treecode\"\n[solver.fmm]\n"
                                                          "tolerance = 1e-9\norder = 12\ntheta = 0.3\nleaf_size = 32\n"));
  EXPECT_EQ(c.evaluator, EvaluatorKind::Treecode);
  EXPECT_EQ(c.fmm_tolerance, 1e-9);
  EXPECT_EQ(c.fmm_order, 12);
  EXPECT_EQ(c.fmm_theta, 0.3);
  EXPECT_EQ(c.fmm_leaf_size, 32);
  EXPECT_HAS(error_of(write("tol.toml", kWing + "[solver]\nevaluator = \"treecode\"\n[solver.fmm]\ntolerence = 1e-3\n")),
             "did you mean 'tolerance'");
  EXPECT_HAS(error_of(write("tol2.toml", kWing + "[solver.fmm]\ntolerance = 2\n")), "'solver.fmm.tolerance'");
  EXPECT_FALSE(c.fmm_segment_split.has_value());
  EXPECT_EQ(read_case(write("split.toml", kWing + "[solver.fmm]\nsegment_split = 2\n")).fmm_segment_split, 2.0);
  const std::string split = error_of(write("split2.toml", kWing + "[solver.fmm]\nsegment_split = 0.1\n"));
  EXPECT_HAS(split, "'solver.fmm.segment_split'");
  EXPECT_HAS(split, "0 (off) or a factor in [0.5, 1e6]");
  // The wake nodes' tolerance: the surface's unless set.
  EXPECT_FALSE(c.fmm_wake_tolerance.has_value());
  EXPECT_EQ(c.wake_tolerance(), 1e-9);
  const CaseSpec w = read_case(write("wtol.toml", kWing + "[solver.fmm]\ntolerance = 1e-4\nwake_tolerance = 1e-2\n"));
  EXPECT_EQ(w.fmm_tolerance, 1e-4);
  EXPECT_EQ(w.wake_tolerance(), 1e-2);
  const std::string wt = error_of(write("wtol2.toml", kWing + "[solver.fmm]\nwake_tolerance = 0.5\n"));
  EXPECT_HAS(wt, "'solver.fmm.wake_tolerance'");
  EXPECT_HAS(wt, "a relative tolerance in [1e-14, 0.1]");
}

// --- missing keys, malformed and missing files -------------------------------------------------------

TEST_F(CaseFile, MissingRequiredKeyNamesTheSurfaceTable) {
  const fs::path f = write("nospan.toml", replace_line(kWing, 16, ""));
  const std::string m = error_of(f);
  EXPECT_HAS(m, (f.string() + ":14:")) << "the line of the [[surface]] header";
  EXPECT_HAS(m, ("'surface[0].span'"));
  EXPECT_HAS(m, ("missing required key (expected a number)"));
}

TEST_F(CaseFile, ErrorInTheSecondSurfaceNamesItsIndex) {
  const fs::path f = write("two.toml", kWing + "[[surface]]\nname = \"tail\"\nspan = 2\n");
  const std::string m = error_of(f);
  EXPECT_HAS(m, (f.string() + ":21:"));
  EXPECT_HAS(m, ("'surface[1].chord': missing required key"));
}

TEST_F(CaseFile, NoSurfaceAtAll) {
  const fs::path f = write("nosurf.toml", "[freestream]\nvelocity = [1, 0, 0]\n");
  std::string m = error_of(f);
  EXPECT_HAS(m, (f.string()));
  EXPECT_HAS(m, ("'surface'"));
  EXPECT_HAS(m, ("at least one [[surface]] table"));
  m = error_of(write("empty.toml", ""));
  EXPECT_HAS(m, ("at least one [[surface]] table"));
  m = error_of(write("single.toml", "[surface]\nspan = 1\nchord = 1\n"));
  EXPECT_HAS(m, (":1:"));
  EXPECT_HAS(m, ("expected one or more [[surface]] tables")) << "[surface] instead of [[surface]]";
}

TEST_F(CaseFile, MalformedTomlNamesTheLine) {
  const fs::path f = write("bad.toml", replace_line(kWing, 6, "velocity = [10.0, 0.0"));
  const std::string m = error_of(f);
  EXPECT_HAS(m, (f.string() + ":7:")) << "where the parser noticed the unclosed array";
  EXPECT_HAS(m, ("malformed TOML"));

  const fs::path g = write("redefined.toml", kWing + "span = 2\n");
  EXPECT_HAS(error_of(g), (g.string() + ":21:"));
  EXPECT_HAS(error_of(g), ("malformed TOML"));

  const fs::path h = write("value.toml", replace_line(kWing, 16, "span = 8 m"));
  EXPECT_HAS(error_of(h), (h.string() + ":16:"));
}

TEST_F(CaseFile, MissingFileAndFolder) {
  const fs::path missing = dir_ / "no-such-case.toml";
  std::string m = error_of(missing);
  EXPECT_HAS(m, (missing.string()));
  EXPECT_HAS(m, ("no such file"));

  m = error_of(dir_);
  EXPECT_HAS(m, (dir_.string()));
  EXPECT_HAS(m, ("is a folder, not a case file"));
}

TEST_F(CaseFile, UnreadableFile) {
  const fs::path locked = write("locked.toml", kWing);
  fs::permissions(locked, fs::perms::none);
  if (std::ifstream(locked)) GTEST_SKIP() << "running with privileges that read any file";
  const std::string m = error_of(locked);
  EXPECT_HAS(m, (locked.string()));
  EXPECT_HAS(m, ("cannot open case file"));
}

TEST_F(CaseFile, DuplicateSurfaceNames) {
  const fs::path f = write("dup.toml", kWing + "[[surface]]\nname = \"wing\"\nspan = 2\nchord = 0.5\n");
  const std::string m = error_of(f);
  EXPECT_HAS(m, (f.string() + ":22:")) << "the second name";
  EXPECT_HAS(m, ("'surface[1].name'"));
  EXPECT_HAS(m, ("surface names must be unique; 'wing' appears twice"));
  // A default name can collide too.
  EXPECT_HAS(error_of(write("dup2.toml", "[[surface]]\nname = \"surface1\"\nspan = 1\nchord = 1\n"
                                          "[[surface]]\nspan = 1\nchord = 1\n")),
              ("'surface1' appears twice"));
  // Two surfaces may share a group.
  const CaseSpec c = read_case(write("groups.toml", kWing + "group = \"aircraft\"\n[[surface]]\nname = \"tail\"\n"
                                                            "group = \"aircraft\"\nspan = 2\nchord = 0.5\n"));
  EXPECT_EQ(c.surfaces[0].group, "aircraft");
  EXPECT_EQ(c.surfaces[1].group, "aircraft");
}

// --- --set overrides -------------------------------------------------------------------------------

TEST_F(CaseFile, SetOverridesNumbersStringsArraysAndNewTables) {
  const fs::path f = write("wing.toml", kWing);
  const CaseSpec c = read_case(f, {"surface.0.chord=2", "surface[0].span=12", "surface.0.spanwise_panels=4",
                                   "solver.evaluator=direct", "solver.lattice=mesh", "simulation.name=\"quoted\"",
                                   "freestream.velocity=[1,0,0.1]", "reference.velocity=3", "output.vtk=false",
                                   "wake.length=1e3", "surface.0.origin=[0, 0, 1]"});
  EXPECT_EQ(c.surfaces[0].plate.chord, 2.0);
  EXPECT_EQ(c.surfaces[0].plate.span, 12.0);
  EXPECT_EQ(c.surfaces[0].plate.spanwise_panels, 4);
  EXPECT_EQ(c.evaluator, EvaluatorKind::Direct) << "a value that is not TOML is taken as a string";
  EXPECT_EQ(c.lattice, fastwake::LatticePlacement::MeshCoincident);
  EXPECT_EQ(c.name, "quoted");
  EXPECT_EQ(c.freestream, fastwake::Vec3(1, 0, 0.1));
  EXPECT_EQ(*c.ref_velocity, 3.0);
  EXPECT_FALSE(c.vtk);
  EXPECT_EQ(*c.wake_length, 1000.0);
  EXPECT_EQ(c.surfaces[0].plate.origin, fastwake::Vec3(0, 0, 1));
  // Untouched keys keep their file values.
  EXPECT_EQ(c.surfaces[0].plate.alpha_deg, 5.0);
  EXPECT_EQ(*c.ref_area, 8.0);
}

TEST_F(CaseFile, SetBothIndexSpellingsAndArrayElements) {
  const fs::path f = write("wing.toml", kWing);
  EXPECT_EQ(read_case(f, {"surface.0.chord=2"}).surfaces[0].plate.chord, 2.0);
  EXPECT_EQ(read_case(f, {"surface[0].chord=2"}).surfaces[0].plate.chord, 2.0);
  EXPECT_EQ(read_case(f, {"freestream.velocity.2=0.5"}).freestream, fastwake::Vec3(10, 0, 0.5));
  EXPECT_EQ(read_case(f, {"freestream.velocity[1]=-1"}).freestream, fastwake::Vec3(10, -1, 1));
  EXPECT_EQ(read_case(f, {"surface.0.chord=2", "surface.0.chord=3"}).surfaces[0].plate.chord, 3.0)
      << "the last --set of a key wins";
  const CaseSpec two = read_case(write("two.toml", kWing + "[[surface]]\nname = \"tail\"\nspan = 2\nchord = 0.5\n"),
                                 {"surface.1.alpha_deg=-2", "surface[1].name=stabiliser"});
  EXPECT_EQ(two.surfaces[0].plate.alpha_deg, 5.0);
  EXPECT_EQ(two.surfaces[1].plate.alpha_deg, -2.0);
  EXPECT_EQ(two.surfaces[1].name, "stabiliser");
}

TEST_F(CaseFile, SetUnknownKeyNamesTheSetArgument) {
  const fs::path f = write("wing.toml", kWing);
  std::string m = error_of(f, {"surface.0.chrod=2"});
  EXPECT_HAS(m, ("--set surface.0.chrod=2: unknown key 'surface[0].chrod'; did you mean 'chord'?"));
  EXPECT_LACKS(m, (f.string())) << "the file is not to blame";
  m = error_of(f, {"solvr.evaluator=direct"});
  EXPECT_HAS(m, ("--set solvr.evaluator=direct: unknown key 'solvr'; did you mean 'solver'?"));
  m = error_of(f, {"solver.evaluatr=direct"});
  EXPECT_HAS(m, ("--set solver.evaluatr=direct: unknown key 'solver.evaluatr'; did you mean 'evaluator'?"));
}

TEST_F(CaseFile, SetBadValuesNameTheSetArgument) {
  const fs::path f = write("wing.toml", kWing);
  std::string m = error_of(f, {"surface[0].span=wide"});
  EXPECT_HAS(m, ("--set surface[0].span=wide: key 'surface[0].span': expected a number, got a string"));
  m = error_of(f, {"surface.0.chordwise_panels=0"});
  EXPECT_HAS(m, ("--set surface.0.chordwise_panels=0: key 'surface[0].chordwise_panels': expected an "
                           "integer in [1, 10000], got 0"));
  m = error_of(f, {"freestream.velocity=[1,0]"});
  EXPECT_HAS(m, ("--set freestream.velocity=[1,0]: key 'freestream.velocity'"));
  m = error_of(f, {"simulation.name=123"});
  EXPECT_HAS(m, ("expected a string, got an integer (123)"));
  EXPECT_HAS(m, ("quote it")) << "explains how to pass a string that looks like a number";
  // An error in a key the override did not touch still blames the file.
  const fs::path g = write("bad.toml", replace_line(kWing, 19, "chordwise_panels = 0"));
  m = error_of(g, {"surface.0.spanwise_panels=4"});
  EXPECT_HAS(m, (g.string() + ":19:"));
}

TEST_F(CaseFile, SetIndexOutOfRangeAndMalformedPaths) {
  const fs::path f = write("wing.toml", kWing);
  std::string m = error_of(f, {"surface.3.chord=2"});
  EXPECT_HAS(m, ("--set surface.3.chord=2: index 3 out of range for 'surface' (it has 1 entry, index 0)"));
  m = error_of(f, {"surface[1].chord=2"});
  EXPECT_HAS(m, ("index 1 out of range for 'surface'"));
  m = error_of(f, {"freestream.velocity.3=1"});
  EXPECT_HAS(m, ("index 3 out of range for 'freestream.velocity' (it has 3 entries, indices 0 to 2)"));
  m = error_of(f, {"surface.chord=2"});
  EXPECT_HAS(m, ("'surface' is an array of tables; give an index, e.g. surface.0.chord or surface[0].chord"));
  m = error_of(f, {"freestream.velocity.x=2"});
  EXPECT_HAS(m, ("'freestream.velocity' is an array of values, not a table"));
  m = error_of(f, {"freestream.density.x=2"});
  EXPECT_HAS(m, ("'freestream.density' is not a table"));
  m = error_of(f, {"reference.area.0=2"});
  EXPECT_HAS(m, ("'reference.area' is not an array"));
  for (const std::string bad : {"surface.0.chord", "=2", "surface..chord=2", "surface[x].chord=2", "surface[0.chord=2"}) {
    m = error_of(f, {bad});
    EXPECT_HAS(m, ("--set " + bad + ":")) << bad;
  }
  EXPECT_HAS(error_of(f, {"surface.0.chord"}), ("expected key.path=value"));
}

TEST(EditDistance, Levenshtein) {
  EXPECT_EQ(fastwake::edit_distance("", ""), 0u);
  EXPECT_EQ(fastwake::edit_distance("", "abc"), 3u);
  EXPECT_EQ(fastwake::edit_distance("chord", "chord"), 0u);
  EXPECT_EQ(fastwake::edit_distance("chrod", "chord"), 2u);
  EXPECT_EQ(fastwake::edit_distance("kitten", "sitting"), 3u);
  EXPECT_EQ(fastwake::edit_distance("span", "spam"), 1u);
}

// --- unsteady and rotor cases ------------------------------------------------------------------

const std::string kRotor =
    "[simulation]\n"
    "type = \"unsteady\"\n"
    "revolutions = 2\n"
    "\n"
    "[[surface]]\n"
    "name = \"rotor\"\n"
    "generator = \"rotor\"\n"
    "radius = 1.0\n"
    "aspect_ratio = 6\n"
    "collective_deg = 8\n"
    "rpm = 1250\n";

TEST_F(CaseFile, RotorCaseDefaultsToHoverAndDerivesTheTimeStep) {
  const CaseSpec c = read_case(write("rotor.toml", kRotor));
  ASSERT_EQ(c.surfaces.size(), 1u);
  EXPECT_TRUE(c.surfaces[0].is_rotor());
  EXPECT_EQ(c.freestream, fastwake::Vec3::Zero());
  EXPECT_NEAR(c.surfaces[0].rotor.omega, 1250 * 2 * fastwake::kPi / 60, 1e-12);
  EXPECT_NEAR(c.surfaces[0].rotor.params.chord, 1.0 / 6.0, 1e-15);
  EXPECT_EQ(c.surfaces[0].rotor.dpsi_deg, 10.0);
  EXPECT_EQ(c.type, fastwake::SimulationType::Unsteady);
}

TEST_F(CaseFile, RotorNeedsItsOwnGroupAndAnUnsteadyCase) {
  const std::string wing_in_rotor_group =
      kRotor + "\n[[surface]]\nname = \"w\"\ngroup = \"rotor\"\nspan = 2\nchord = 0.5\n";
  EXPECT_HAS(error_of(write("g.toml", wing_in_rotor_group)), "give every rotor a group of its own");
  const std::string two_rotors = kRotor + "group = \"rotors\"\n\n[[surface]]\nname = \"r2\"\ngenerator = \"rotor\"\n"
                                          "group = \"rotors\"\nradius = 1\nchord = 0.1\ncollective_deg = 5\nrpm = 100\n";
  EXPECT_HAS(error_of(write("g2.toml", two_rotors)), "give every rotor a group of its own");
  std::string steady = kRotor;
  steady.replace(steady.find("\"unsteady\""), 10, "\"steady\"");
  const std::string m = error_of(write("s.toml", steady));
  EXPECT_HAS(m, "rotors need simulation.type = \"unsteady\"");
  EXPECT_EQ(m.find(":0:"), std::string::npos) << m;
}

TEST_F(CaseFile, RotorPlanformTablesAndTheirErrors) {
  std::string table = kRotor;
  table.replace(table.find("aspect_ratio = 6\n"), 17,
                "chord_table = [[0.2, 0.2], [1.0, 0.1]]\ntwist_table = [[0.0, 0.0], [1.0, -8]]\n");
  const CaseSpec c = read_case(write("t.toml", table));
  EXPECT_EQ(c.surfaces[0].rotor.params.chord_table.size(), 2u);
  EXPECT_NEAR(c.surfaces[0].rotor.params.chord_at(0.6), 0.15, 1e-15);
  EXPECT_NEAR(c.surfaces[0].rotor.params.pitch_deg_at(1.0), 8 - 8 + 6, 1e-12);  // 8 + (−8) − (−6)
  const CaseSpec tapered = read_case(write("tp.toml", kRotor + "taper_ratio = 0.5\n"));
  EXPECT_NEAR(tapered.surfaces[0].rotor.params.chord_at(1.0), 0.5 / 6.0, 1e-15);
  struct Bad {
    std::string from, to, message;
  };
  for (const Bad& b : std::vector<Bad>{
           {"aspect_ratio = 6\n", "chord_table = [[0.3, 0.2], [1.0, 0.1]]\n",
            "key 'surface[0].chord_table': the table must cover the blade, r/R from the root cutout 0.200000 to 1"},
           {"aspect_ratio = 6\n", "chord_table = [[0.2, 0.2], [0.1, 0.1], [1.0, 0.1]]\n",
            "key 'surface[0].chord_table': r/R must increase strictly; element 1"},
           {"aspect_ratio = 6\n", "chord_table = [[0.0, 0.2], [1.0, -0.1]]\n",
            "key 'surface[0].chord_table': element 1: expected a positive chord"},
           {"aspect_ratio = 6\n", "aspect_ratio = 6\nchord_table = [[0.0, 0.2], [1.0, 0.1]]\n",
            "key 'surface[0].aspect_ratio': chord_table gives the chord"},
           {"aspect_ratio = 6\n", "aspect_ratio = 6\ntwist_deg = -8\ntwist_table = [[0.0, 0.0], [1.0, -8]]\n",
            "key 'surface[0].twist_deg': give either twist_deg (linear) or twist_table"},
           {"aspect_ratio = 6\n", "aspect_ratio = 6\ntaper_ratio = 0\n", "key 'surface[0].taper_ratio': expected a tip/root chord ratio"},
       }) {
    std::string text = kRotor;
    text.replace(text.find(b.from), b.from.size(), b.to);
    EXPECT_HAS(error_of(write("bad.toml", text)), b.message);
  }
}

TEST_F(CaseFile, UnsteadyWingNeedsDtAndAReferenceSpeed) {
  std::string w = kWing;
  w.replace(w.find("\"steady\""), 8, "\"unsteady\"\nsteps = 10");
  EXPECT_HAS(error_of(write("dt.toml", w)), "'simulation.dt': missing required key");
  std::string still = w;
  still.replace(still.find("steps = 10"), 10, "steps = 10\ndt = 0.1");
  still.replace(still.find("velocity = [10.0, 0.0, 1.0]"), 27, "velocity = [0, 0, 0]");
  EXPECT_HAS(error_of(write("still.toml", still)), "set freestream.velocity or reference.velocity");
  EXPECT_HAS(error_of(write("rev.toml", w + "dt = 0.1\naverage_revolutions = 2\n"), {}),
             "unknown key");  // average_revolutions belongs to [simulation], not [[surface]]
  std::string avg = w;
  avg.replace(avg.find("steps = 10"), 10, "steps = 10\ndt = 0.1\naverage_revolutions = 2");
  EXPECT_HAS(error_of(write("avg.toml", avg)), "only rotor cases count revolutions");
}

TEST_F(CaseFile, CoreGrowthNeedsTheKinematicViscosity) {
  const CaseSpec plain = read_case(write("plain.toml", kRotor));
  EXPECT_EQ(plain.core_growth, CoreGrowth::None);
  EXPECT_EQ(plain.core_growth_factor, 1.0);
  EXPECT_FALSE(plain.kinematic_viscosity);
  const CaseSpec grown = read_case(write("grow.toml", kRotor),
                                   {"solver.core_growth=\"diffusion\"", "solver.core_growth_factor=20",
                                    "freestream.kinematic_viscosity=1.46e-5"});
  EXPECT_EQ(grown.core_growth, CoreGrowth::Diffusion);
  EXPECT_EQ(grown.core_growth_factor, 20.0);
  EXPECT_EQ(*grown.kinematic_viscosity, 1.46e-5);
  const std::string m = error_of(write("nonu.toml", kRotor), {"solver.core_growth=\"diffusion\""});
  EXPECT_HAS(m, "'freestream.kinematic_viscosity': missing");
  EXPECT_HAS(m, "core_growth");
  EXPECT_HAS(error_of(write("delta.toml", kRotor), {"solver.core_growth_factor=0.5"}),
             "an eddy-viscosity factor in [1, 1e6]");
  EXPECT_HAS(error_of(write("nu.toml", kRotor), {"freestream.kinematic_viscosity=-1"}),
             "a positive kinematic viscosity");
  EXPECT_HAS(error_of(write("kind.toml", kRotor), {"solver.core_growth=\"difusion\""}), "diffusion");
}

TEST_F(CaseFile, SetAddressesASurfaceByItsName) {
  // docs/case-file.md's example: --set rotor.collective_deg=5 for the surface named "rotor".
  const CaseSpec c = read_case(write("rotor.toml", kRotor), {"rotor.collective_deg=5", "rotor.blades=3"});
  EXPECT_EQ(c.surfaces[0].rotor.params.collective_deg, 5.0);
  EXPECT_EQ(c.surfaces[0].rotor.params.blades, 3);
  EXPECT_HAS(error_of(write("rotor2.toml", kRotor), {"rotor.colective_deg=5"}), "did you mean 'collective_deg'");
}

}  // namespace

namespace fastwake {
namespace {

TEST_F(CaseFile, WingPlanformAndMeanLineTablesAndTheirErrors) {
  // kWing's lines 16-20: span, chord, alpha_deg, panels.
  std::string wing = replace_line(kWing, 17, "chord_table = [[0, 1.0], [1, 0.5]]");
  CaseSpec c = read_case(write("t.toml", wing + "twist_table = [[0, 1], [0.5, 0], [1, -2]]\ncamber_table = [[0, 0], [0.3, 0.04], [1, 0]]\n"));
  EXPECT_EQ(c.surfaces[0].plate.chord_table.size(), 2u);
  EXPECT_EQ(c.surfaces[0].plate.chord, 1.0);
  EXPECT_EQ(c.surfaces[0].plate.twist_deg_at(0.25), 0.5);
  EXPECT_EQ(c.surfaces[0].plate.camber.table.size(), 3u);
  fs::path f = write("a.toml", kWing + "chord_table = [[0, 1.0], [1, 0.5]]\n");
  EXPECT_HAS(error_of(f), f.string() + at_line(17) + " key 'surface[0].chord': chord_table gives the chord");
  f = write("b.toml", wing + "twist_table = [[0, 1], [0.8, 0]]\n");
  EXPECT_HAS(error_of(f), "the table must cover the half span, |2y/span| from 0.000000 to 1; it covers 0.000000 ... 0.800000");
  f = write("c.toml", kWing + "camber_table = [[0, 0], [0.5, 0.03], [1, 0.01]]\n");
  EXPECT_HAS(error_of(f), f.string() + at_line(21) + " key 'surface[0].camber_table': a mean line starts and ends on the chord line");
  f = write("d.toml", kWing + "camber = \"2412\"\ncamber_table = [[0, 0], [1, 0]]\n");
  EXPECT_HAS(error_of(f), "key 'surface[0].camber': give either camber (a NACA 4-digit code) or camber_table, not both");
  f = write("e.toml", kWing + "camber_table = [[0, 0], [0.6, 0.02], [0.5, 0.01], [1, 0]]\n");
  EXPECT_HAS(error_of(f), "x/c must increase strictly; element 2 has x/c 0.500000 after 0.600000");
}

TEST_F(CaseFile, ViscousCorrectionNeedsAPolarAndSaneIterationKeys) {
  const fs::path f = write("v.toml", kWing + "viscous_correction = true\n");
  std::string m = error_of(f);
  EXPECT_HAS(m, f.string() + at_line(21) + " key 'surface[0].viscous_correction': ");
  EXPECT_HAS(m, "give section_polar too");
  write("p.csv", "alpha_deg,cl,cd\n-10,-1.0,0.01\n10,1.0,0.01\n");
  const fs::path g = write("w.toml", kWing + "section_polar = \"p.csv\"\nviscous_correction = true\n[solver.viscous]\nrelaxation = 2.0\n");
  m = error_of(g);
  EXPECT_HAS(m, g.string() + at_line(24) + " key 'solver.viscous.relaxation': ");
  EXPECT_HAS(m, "a relaxation factor in (0, 1.5]");
  const CaseSpec c = read_case(g, {"solver.viscous.relaxation=0.5", "solver.viscous.max_iterations=7"});
  EXPECT_TRUE(c.surfaces[0].section.viscous_correction);
  EXPECT_EQ(c.viscous.relaxation, 0.5);
  EXPECT_EQ(c.viscous.max_iterations, 7);
  // A closed body has no sections.
  const fs::path s = write("s.toml", "[simulation]\ntype = \"steady\"\n[[surface]]\ngenerator = \"sphere\"\nsection_polar = \"p.csv\"\n");
  EXPECT_HAS(error_of(s), "unknown key 'surface[0].section_polar'");
}

}  // namespace
}  // namespace fastwake
