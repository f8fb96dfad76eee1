// Surfaces from other tools (issue 24, parts 2 and 3): lifting surfaces from mesh files (OBJ,
// Gmsh, PLY) against FastWake's own generator, their refusals, and GUAVLAM cases imported and run
// against the native cases of the same geometry (cases/guavlam).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/case.hpp"
#include "core/generators.hpp"
#include "core/guavlam.hpp"
#include "process.hpp"
#include "scratch_case.hpp"

namespace fs = std::filesystem;
using fastwake_test::lines;
using fastwake_test::slurp;
using fastwake_test::split;

#define EXPECT_HAS(text, part) \
  EXPECT_NE(std::string(text).find(part), std::string::npos) << "text:     " << (text) << "\nexpected: ... " << (part) << " ...\n"

namespace {

/// loads.csv as numbers, with its header.
struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  int column(const std::string& name) const {
    const auto it = std::find(header.begin(), header.end(), name);
    return it == header.end() ? -1 : static_cast<int>(it - header.begin());
  }
};
Table loads(const fs::path& dir) {
  Table t;
  const std::vector<std::string> ls = lines(slurp(dir / "loads.csv"));
  t.header = split(ls.at(0));
  for (size_t i = 1; i < ls.size(); ++i) {
    std::vector<double> row;
    for (const std::string& f : split(ls[i])) row.push_back(std::stod(f));
    t.rows.push_back(row);
  }
  return t;
}

/// The largest difference of the columns `a` shares with `b` (starting with `prefix`), relative
/// to the largest value of those columns; the number of columns compared in `compared`.
double relative_difference(const Table& a, const Table& b, const std::string& prefix, int& compared) {
  EXPECT_EQ(a.rows.size(), b.rows.size());
  double diff = 0, scale = 0;
  compared = 0;
  for (size_t c = 0; c < a.header.size(); ++c) {
    if (a.header[c].rfind(prefix, 0) != 0) continue;
    const int k = b.column(a.header[c]);
    if (k < 0) continue;
    ++compared;
    for (size_t r = 0; r < std::min(a.rows.size(), b.rows.size()); ++r) {
      diff = std::max(diff, std::abs(a.rows[r][c] - b.rows[r][static_cast<size_t>(k)]));
      scale = std::max(scale, std::abs(a.rows[r][c]));
    }
  }
  return diff / scale;
}

const char* kSteadyHead = "[simulation]\ntype = \"steady\"\n[freestream]\nvelocity = [1, 0, 0]\n[output]\nvtk = false\n";
const char* kPlate = "[[surface]]\nname = \"wing\"\nspan = 4\nchord = 1\nalpha_deg = 5\nchordwise_panels = 4\nspanwise_panels = 8\n";

/// The generator's plate written as a mesh file: faces span strip by span strip (not the grid's
/// order), each starting at another corner, optionally walked the other way round (normals down).
enum class Format { Obj, Msh, Ply };
std::string plate_mesh(Format f, bool te_lines, bool clockwise) {
  fastwake::FlatPlateParams p;
  p.span = 4;
  p.chord = 1;
  p.alpha_deg = 5;
  p.chordwise_panels = 4;
  p.spanwise_panels = 8;
  p.spanwise_spacing = fastwake::Spacing::Cosine;
  const fastwake::Surface s = fastwake::make_flat_plate(p, "wing", "wing");
  const fastwake::StructuredGrid g = *s.grid;
  std::vector<std::array<int, 4>> faces;
  for (int j = 0; j < g.spanwise; ++j)
    for (int i = 0; i < g.chordwise; ++i) {
      std::array<int, 4> q{g.node(i, j), g.node(i + 1, j), g.node(i + 1, j + 1), g.node(i, j + 1)};
      if (clockwise) std::reverse(q.begin(), q.end());
      std::rotate(q.begin(), q.begin() + (i + j) % 4, q.end());
      faces.push_back(q);
    }
  std::ostringstream os;
  os.precision(17);
  const int n = s.mesh.num_nodes();
  if (f == Format::Obj) {
    for (int k = 0; k < n; ++k) os << "v " << s.mesh.nodes(0, k) << " " << s.mesh.nodes(1, k) << " " << s.mesh.nodes(2, k) << "\n";
    for (const auto& q : faces) os << "f " << q[0] + 1 << " " << q[1] + 1 << " " << q[2] + 1 << " " << q[3] + 1 << "\n";
    if (te_lines) {
      os << "l";
      for (int t : s.trailing_edge) os << " " << t + 1;
      os << "\n";
    }
  } else if (f == Format::Msh) {
    os << "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n" << n << "\n";
    for (int k = 0; k < n; ++k) os << k + 1 << " " << s.mesh.nodes(0, k) << " " << s.mesh.nodes(1, k) << " " << s.mesh.nodes(2, k) << "\n";
    const int nl = te_lines ? g.spanwise : 0;
    os << "$EndNodes\n$Elements\n" << faces.size() + static_cast<size_t>(nl) << "\n";
    int e = 1;
    for (int j = 0; j < nl; ++j) os << e++ << " 1 2 2 2 " << s.trailing_edge[j] + 1 << " " << s.trailing_edge[j + 1] + 1 << "\n";
    for (const auto& q : faces) os << e++ << " 3 2 1 1 " << q[0] + 1 << " " << q[1] + 1 << " " << q[2] + 1 << " " << q[3] + 1 << "\n";
    os << "$EndElements\n";
  } else {
    os << "ply\nformat ascii 1.0\nelement vertex " << n << "\nproperty double x\nproperty double y\nproperty double z\n"
       << "element face " << faces.size() << "\nproperty list uchar int vertex_indices\nend_header\n";
    for (int k = 0; k < n; ++k) os << s.mesh.nodes(0, k) << " " << s.mesh.nodes(1, k) << " " << s.mesh.nodes(2, k) << "\n";
    for (const auto& q : faces) os << "4 " << q[0] << " " << q[1] << " " << q[2] << " " << q[3] << "\n";
  }
  return os.str();
}

std::string mesh_surface(const std::string& file, const std::string& extra = "") {
  return "[[surface]]\nname = \"wing\"\ngenerator = \"mesh\"\nclosed = false\nfile = \"" + file + "\"\n" + extra;
}

}  // namespace

// The plate read back from an OBJ file is the generator's plate: the same nodes in the same grid
// order, so the same loads to the last bit, whether the trailing edge comes from the file's `l`
// record or from trailing_edge = "+x".
TEST(LiftingMesh, ObjPatchGivesTheGeneratorsLoadsToTheBit) {
  fastwake_test::ScratchCase s("lifting_obj");
  s.write("plate.obj", plate_mesh(Format::Obj, true, false));
  s.write("nolines.obj", plate_mesh(Format::Obj, false, false));
  s.run(s.write("native.toml", std::string(kSteadyHead) + kPlate), "native");
  s.run(s.write("obj.toml", kSteadyHead + mesh_surface("plate.obj")), "obj");
  s.run(s.write("dir.toml", kSteadyHead + mesh_surface("nolines.obj", "trailing_edge = \"+x\"\n")), "dir");
  const Table native = loads(s.dir / "native");
  ASSERT_GT(native.rows.at(0).at(static_cast<size_t>(native.column("CFz"))), 0.3);
  for (const char* run : {"obj", "dir"}) {
    const Table t = loads(s.dir / run);
    EXPECT_EQ(t.header, native.header);
    EXPECT_EQ(t.rows, native.rows) << run;
  }
  // The spanwise strips are the generator's too.
  EXPECT_EQ(slurp(s.dir / "obj" / "spanwise.csv"), slurp(s.dir / "native" / "spanwise.csv"));
}

// Faces walked the other way round (normals down), Gmsh's reader with line elements, and Assimp's
// PLY (single precision) with the trailing edge by direction: the same wing.
TEST(LiftingMesh, ReversedFacesGmshAndPlyGiveTheSameWing) {
  fastwake_test::ScratchCase s("lifting_formats");
  s.write("cw.obj", plate_mesh(Format::Obj, true, true));
  s.write("plate.msh", plate_mesh(Format::Msh, true, false));
  s.write("plate.ply", plate_mesh(Format::Ply, false, false));
  s.run(s.write("native.toml", std::string(kSteadyHead) + kPlate), "native");
  s.run(s.write("cw.toml", kSteadyHead + mesh_surface("cw.obj")), "cw");
  s.run(s.write("msh.toml", kSteadyHead + mesh_surface("plate.msh")), "msh");
  s.run(s.write("ply.toml", kSteadyHead + mesh_surface("plate.ply", "trailing_edge = \"+x\"\n")), "ply");
  const Table native = loads(s.dir / "native");
  int n = 0;
  EXPECT_LT(relative_difference(native, loads(s.dir / "cw"), "wing.C", n), 1e-12) << "normals down: the same forces";
  EXPECT_EQ(n, 6);
  EXPECT_EQ(loads(s.dir / "msh").rows, native.rows) << "Gmsh keeps doubles";
  const double ply = relative_difference(native, loads(s.dir / "ply"), "wing.C", n);
  EXPECT_LT(ply, 1e-6) << "PLY through Assimp: single-precision nodes";
  EXPECT_GT(ply, 0.0);
}

TEST(LiftingMesh, RefusesWhatIsNotAStructuredPatchWithATrailingEdge) {
  fastwake_test::ScratchCase s("lifting_bad");
  auto check = [&](const std::string& tag, const std::string& mesh, const std::string& extra, const std::string& expected) {
    s.write(tag + ".obj", mesh);
    const fs::path c = s.write(tag + ".toml", kSteadyHead + mesh_surface(tag + ".obj", extra));
    const fastwake_test::Result r = fastwake_test::run_command(std::string(FASTWAKE_EXE) + " check " + fastwake_test::quote(c),
                                                               s.dir / "out.txt", s.dir / "err.txt");
    EXPECT_EQ(r.code, 2) << tag;
    EXPECT_HAS(r.err, tag + ".toml:");
    EXPECT_HAS(r.err, "key 'surface[0].file'");
    EXPECT_HAS(r.err, expected);
  };
  // A 3 x 3 node patch (2 x 2 panels): nodes k = 3 i + j + 1.
  const std::string nodes = "v 0 0 0\nv 0 1 0\nv 0 2 0\nv 1 0 0\nv 1 1 0\nv 1 2 0\nv 2 0 0\nv 2 1 0\nv 2 2 0\n";
  const std::string quads = "f 1 4 5 2\nf 2 5 6 3\nf 4 7 8 5\nf 5 8 9 6\n";
  check("triangle", nodes + "f 1 4 5\nf 1 5 2\nf 2 5 6 3\nf 4 7 8 5\nf 5 8 9 6\nl 7 8 9\n", "", "panel 1 is a triangle");
  check("lshape", nodes + "f 1 4 5 2\nf 2 5 6 3\nf 4 7 8 5\nl 7 8\n", "", "corners");
  check("halfside", nodes + quads + "l 7 8\n", "", "not exactly one whole side of the patch");
  check("nolines", nodes + quads, "", "no line elements mark the trailing edge");
  check("flipped", nodes + "f 1 4 5 2\nf 2 3 6 5\nf 4 7 8 5\nf 5 8 9 6\nl 7 8 9\n", "", "not consistently oriented");
  check("ambiguous", nodes + quads, "trailing_edge = \"+z\"\n", "equally far along the trailing-edge direction");
  // A closed body sheds nothing: trailing_edge is not its key.
  s.write("box.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
                     "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n");
  const fs::path c = s.write("box.toml", std::string(kSteadyHead) +
                                             "[[surface]]\ngenerator = \"mesh\"\nfile = \"box.obj\"\ntrailing_edge = \"+x\"\n");
  const fastwake_test::Result r = fastwake_test::run_command(std::string(FASTWAKE_EXE) + " check " + fastwake_test::quote(c),
                                                             s.dir / "out.txt", s.dir / "err.txt");
  EXPECT_EQ(r.code, 2);
  EXPECT_HAS(r.err, "key 'surface[0].trailing_edge'");
}

// The thesis-format cases (cases/guavlam, written by write_cases.py) imported and run: the loads of
// FastWake's own plate and rotor generators, step by step, to rounding. The rotor's second blade
// comes from the first by its Euler angles, and both spin up with GUAVLAM's slow start (SLOW); a
// wrong angle convention, slow start, time step or trailing edge changes the loads at the 1e-3 level.
TEST(Guavlam, PlateAndRotorGiveTheNativeLoads) {
  fastwake_test::ScratchCase s("guavlam");
  const fs::path cases = fs::path(FASTWAKE_SOURCE_DIR) / "cases" / "guavlam";
  for (const std::string name : {"plate", "rotor"}) {
    const fs::path written = fastwake::import_guavlam(cases / name / "CaseControl", s.dir / ("import-" + name));
    EXPECT_EQ(written, s.dir / ("import-" + name) / "case.toml");
    s.run(written, "imported-" + name, {"output.vtk=false"});
    s.run(cases / name / "native.toml", "native-" + name, {"output.vtk=false"});
    const Table native = loads(s.dir / ("native-" + name)), imported = loads(s.dir / ("imported-" + name));
    int compared = 0;
    EXPECT_LT(relative_difference(native, imported, "group1.C", compared), 1e-12) << name;
    EXPECT_EQ(compared, 6) << name;
    // GUAVLAM's states 0 … final (19 and 35) are FastWake's steps = final.
    EXPECT_EQ(imported.rows.size(), name == "plate" ? 20u : 36u);
    if (name == "rotor") {
      // GUAVLAM's rotor coefficient (thesis, R = 1, Omega = 1): CT = CfZ / (2 pi).
      const auto& last = imported.rows.back();
      const double ct = native.rows.back()[static_cast<size_t>(native.column("group1.CT"))];
      EXPECT_GT(ct, 0.004);
      EXPECT_NEAR(last[static_cast<size_t>(imported.column("group1.CFz"))] / (2 * fastwake::kPi), ct, 1e-12);
    }
  }
}

// The thesis' sphere (test case 1) as GUAVLAM may write it, its LOCMAT walking the panels inward and
// its poles quadrilaterals with a repeated node: imported with the faces reversed (and a note), it is
// the sphere generator's lat-long mesh and gives its velocities.
TEST(Guavlam, InwardSphereIsReversedAndGivesTheGeneratorsFlow) {
  fastwake_test::ScratchCase s("guavlam_sphere");
  const fs::path sphere = fs::path(FASTWAKE_SOURCE_DIR) / "cases" / "guavlam" / "sphere";
  std::vector<std::string> notes;
  const fs::path written = fastwake::import_guavlam(sphere / "CaseControl", s.dir / "import", &notes);
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_HAS(notes[0], "sphere.obj has them reversed");
  const std::string probes = "output.probes=[[1.5, 0, 0], [0, 0, 1.5], [0.3, 0.2, 1.4], [-2, 0.5, 0]]";
  s.run(written, "imported", {probes});
  s.run(sphere / "native.toml", "native");
  const std::vector<std::string> a = lines(slurp(s.dir / "imported" / "probes.csv")), b = lines(slurp(s.dir / "native" / "probes.csv"));
  ASSERT_EQ(a.size(), b.size());
  ASSERT_GE(a.size(), 5u);
  for (size_t r = 1; r < a.size(); ++r) {
    const std::vector<std::string> x = split(a[r]), y = split(b[r]);
    ASSERT_EQ(x.size(), 6u);
    for (size_t c = 3; c < 6; ++c) EXPECT_NEAR(std::stod(x[c]), std::stod(y[c]), 1e-12) << a[r];
  }
  // Upstream of the sphere the flow is slowed (potential flow: 1 - 1/1.5^3 = 0.70 at x = 1.5).
  EXPECT_NEAR(std::stod(split(a[1])[3]), 0.70, 0.05);
}

// Every malformed GUAVLAM file is refused naming the file and line, and the import leaves nothing.
TEST(Guavlam, MalformedFilesAreRefusedWithFileAndLineAndNothingWritten) {
  fastwake_test::ScratchCase s("guavlam_bad");
  const fs::path plate = fs::path(FASTWAKE_SOURCE_DIR) / "cases" / "guavlam" / "plate";
  struct Mutation {
    std::string file;  // in the plate folder
    std::string find;  // the line to change: the first line equal to this, plus `offset` lines
    int offset;
    std::string replace;  // "" : delete the line; "<cut>": cut the file there
    std::string expected;
    bool at_line;  // the message names the changed line
  };
  const std::vector<Mutation> mutations = {
      {"plate.geom", "LOCMAT", 1, "99 10 6 1", "LOCMAT entry 1 (panel 1) is 99, expected 1 to 45", true},
      {"plate.geom", "NODESLOC", 2, "1.0Q+00", "expected NODESLOC value 2 (a finite number), found '1.0Q+00'", true},
      {"plate.geom", "NODESLOC", 3, "<cut>", "the file ends where NODESLOC value 3 was expected", false},
      {"plate.geom", "NBMAT", 0, "NBMATT", "unknown block 'NBMATT'", true},
      {"plate.geom", "VEL", 3, "0.0D+00 7", "expected a block name, found the number '7'", true},
      {"plate.geom", "EANGLES", 3, "0.0D+00", "COORDSYS is not the body axes of EANGLES", false},
      {"plate.geom", "NODESXYZ", 1, "0.5D+00", "NODESXYZ node 1 is", false},
      {"plate.geom", "GROUP", 0, "GROUP 3", "GROUP 3 but the CaseControl announces 1 groups", true},
      {"plate.wake", "TELSSI", 1, "1", "TELSSI does not list the trailing-edge panels", false},
      {"plate.wake", "CORMAP", 1, "2", "CORMAP must equal CORNERS", false},
      {"plate.wake", "ROOT", 1, "maybe", "expected ROOT (T or F), found 'maybe'", true},
      {"CaseControl", "19", 0, "-1", "this is a restart CaseControl", true},
      {"CaseControl", "19", 1, "5", "a restart of a GUAVLAM run is not imported", true},
      {"CaseControl", "plate.geom", 0, "missing.geom", "the .geom file 'missing.geom' does not exist", true},
      {"CaseControl", "19", 2, "abc", "expected the time step dt (a finite number), found 'abc'", true},
  };
  for (size_t m = 0; m < mutations.size(); ++m) {
    const Mutation& mu = mutations[m];
    const fs::path dir = s.dir / ("case" + std::to_string(m));
    fs::create_directories(dir);
    int changed = 0;
    for (const char* f : {"CaseControl", "plate.geom", "plate.wake"}) {
      std::vector<std::string> ls = lines(slurp(plate / f));
      if (mu.file == f) {
        const auto at = std::find(ls.begin(), ls.end(), mu.find);
        ASSERT_NE(at, ls.end()) << mu.find;
        const size_t k = static_cast<size_t>(at - ls.begin()) + static_cast<size_t>(mu.offset);
        changed = static_cast<int>(k) + 1;
        if (mu.replace == "<cut>") ls.resize(k);
        else ls[k] = mu.replace;
      }
      std::ofstream o(dir / f);
      for (const std::string& l : ls) o << l << "\n";
    }
    const fs::path out = s.dir / ("out" + std::to_string(m));
    try {
      fastwake::import_guavlam(dir / "CaseControl", out);
      ADD_FAILURE() << "accepted: " << mu.expected;
    } catch (const fastwake::InputError& e) {
      const std::string where = (dir / mu.file).string() + ":";
      EXPECT_HAS(e.what(), where);
      EXPECT_HAS(e.what(), mu.expected);
      if (mu.at_line) {
        EXPECT_HAS(e.what(), where + std::to_string(changed) + ":");
      }
    }
    EXPECT_FALSE(fs::exists(out)) << mu.expected;
  }
  // Through the command: exit code 2, and the message.
  const fastwake_test::Result r = fastwake_test::run_command(
      std::string(FASTWAKE_EXE) + " import-guavlam " + fastwake_test::quote(s.dir / "case0" / "CaseControl") + " --out " +
          fastwake_test::quote(s.dir / "cli"),
      s.dir / "out.txt", s.dir / "err.txt");
  EXPECT_EQ(r.code, 2);
  EXPECT_HAS(r.err, "plate.geom:");
  EXPECT_FALSE(fs::exists(s.dir / "cli"));
}
