// Closed-body cases through the `fastwake` command (issue 5): the sphere case with both linear
// solvers, its probes against potential flow, and the input errors of the closed-body and probe keys.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "core/closed_body.hpp"

namespace fs = std::filesystem;

#define EXPECT_HAS(text, part) \
  EXPECT_NE(std::string(text).find(part), std::string::npos) << "text:     " << (text) << "\nexpected: ... " << (part) << " ...\n"

namespace {

const fs::path kSphere = fs::path(FASTWAKE_SOURCE_DIR) / "cases" / "sphere" / "sphere.toml";
// 512 panels: each run well under a second.
const std::string kSmall = " --set surface.0.latitude_panels=16 --set surface.0.longitude_panels=32 --set output.vtk=false";

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct Result {
  int code = -1;
  std::string err;
};

class ClosedCli : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("fastwake_closed_cli_" + std::to_string(::getpid()) + "_" + info->name());
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  Result fastwake(const std::string& args) const {
    const fs::path err = dir_ / "stderr.txt";
    const std::string cmd = std::string("'") + FASTWAKE_EXE + "' " + args + " >/dev/null 2>'" + err.string() + "'";
    const int status = std::system(cmd.c_str());
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(err)};
  }
  fs::path write(const std::string& name, const std::string& text) const {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p;
  }
  /// probes.csv as a 6×M matrix (x, y, z, u, v, w).
  static Eigen::MatrixXd probes(const fs::path& dir) {
    std::ifstream in(dir / "probes.csv");
    std::string line;
    std::getline(in, line);
    EXPECT_EQ(line, "x,y,z,u,v,w");
    std::vector<double> v;
    while (std::getline(in, line)) {
      std::stringstream ss(line);
      for (std::string f; std::getline(ss, f, ',');) v.push_back(std::stod(f));
    }
    return Eigen::Map<Eigen::MatrixXd>(v.data(), 6, static_cast<Eigen::Index>(v.size() / 6));
  }
  fs::path dir_;
};

/// Potential flow past a sphere of radius 1 at the origin, V∞ = (1, 0, 0): V∞ plus a doublet,
/// u = x̂ + ½(x̂/r³ − 3x r⃗/r⁵).
Eigen::Vector3d sphere_flow(const Eigen::Vector3d& p) {
  const double r = p.norm();
  return Eigen::Vector3d::UnitX() + 0.5 * (Eigen::Vector3d::UnitX() / std::pow(r, 3) - 3.0 * p.x() * p / std::pow(r, 5));
}

// The sphere case with 512 panels, with the pinned LU and with GMRES. Probes on the circle
// r = 1.5 against the analytic flow: measured maximum error 0.0042 V∞ (with the case file's
// 2048 panels: 0.0023, first order); the two solvers' probe velocities agree to 1e-12.
TEST_F(ClosedCli, SphereCaseWithBothSolversAndProbes) {
  const Result lu = fastwake("run '" + kSphere.string() + "' --quiet --out '" + (dir_ / "lu").string() + "'" + kSmall);
  ASSERT_EQ(lu.code, 0) << lu.err;
  const Result gm = fastwake("run '" + kSphere.string() + "' --quiet --out '" + (dir_ / "gmres").string() + "'" + kSmall +
                             " --set solver.linear=gmres");
  ASSERT_EQ(gm.code, 0) << gm.err;
  const auto s_lu = nlohmann::json::parse(slurp(dir_ / "lu" / "summary.json"));
  const auto s_gm = nlohmann::json::parse(slurp(dir_ / "gmres" / "summary.json"));
  EXPECT_EQ(s_lu["solver"]["linear"], "lu");
  EXPECT_EQ(s_lu["solver"]["pinned_rings"], 1);
  EXPECT_GT(s_lu["solver"]["rcond"].get<double>(), 1e-6);
  EXPECT_EQ(s_gm["solver"]["linear"], "gmres");
  EXPECT_TRUE(s_gm["solver"]["gmres"]["converged"].get<bool>());
  EXPECT_LE(s_gm["solver"]["gmres"]["residual"].get<double>(), 1e-10);
  EXPECT_GT(s_gm["solver"]["gmres"]["iterations"].get<int>(), 0);
  EXPECT_LT(s_gm["solver"]["gmres"]["iterations"].get<int>(), 40);
  EXPECT_GT(s_gm["solver"]["gmres"]["near_field_nonzeros"].get<int>(), 512);
  // d'Alembert.
  EXPECT_LT(std::abs(s_lu["coefficients"]["final"]["total"]["CD"].get<double>()), 1e-10);

  const Eigen::MatrixXd a = probes(dir_ / "lu"), b = probes(dir_ / "gmres");
  ASSERT_EQ(a.cols(), 72);
  ASSERT_EQ(b.cols(), 72);
  double worst = 0;
  for (Eigen::Index i = 0; i < a.cols(); ++i) {
    const Eigen::Vector3d x = a.col(i).head<3>();
    EXPECT_NEAR(x.norm(), 1.5, 1e-9);
    EXPECT_NEAR(x.y(), 0.0, 1e-12) << "probes lie in the x-z plane";
    worst = std::max(worst, (Eigen::Vector3d(a.col(i).tail<3>()) - sphere_flow(x)).norm());
  }
  EXPECT_LT(worst, 0.008) << "largest probe velocity error against potential flow";
  EXPECT_GT(worst, 1e-4) << "a discrete lattice cannot be exact: is the analytic flow compared with itself?";
  EXPECT_LT((a.bottomRows(3) - b.bottomRows(3)).norm() / a.bottomRows(3).norm(), 1e-8);
}

TEST_F(ClosedCli, ProbeListLineAndPlane) {
  const fs::path f = write("p.toml", slurp(kSphere).substr(0, slurp(kSphere).find("[output.probes]")) +
                                         "probes = [[3, 0, 0], [0, 0, 3]]\n" + slurp(kSphere).substr(slurp(kSphere).find("[[surface]]")));
  ASSERT_EQ(fastwake("run '" + f.string() + "' --quiet --out '" + (dir_ / "list").string() + "'" + kSmall).code, 0);
  const Eigen::MatrixXd p = probes(dir_ / "list");
  ASSERT_EQ(p.cols(), 2);
  EXPECT_NEAR(p(3, 0), sphere_flow(Eigen::Vector3d(3, 0, 0)).x(), 2e-3);
  EXPECT_NEAR(p(3, 1), sphere_flow(Eigen::Vector3d(0, 0, 3)).x(), 2e-3);
  const std::string sets =
      "[[output.probes]]\ntype = \"line\"\nstart = [2, 0, 0]\nend = [4, 0, 0]\npoints = 3\n"
      "[[output.probes]]\ntype = \"plane\"\norigin = [-3, -3, 2]\nu = [6, 0, 0]\nv = [0, 6, 0]\npoints = [4, 5]\n";
  const fs::path g = write("q.toml", slurp(kSphere).substr(0, slurp(kSphere).find("[output.probes]")) + sets +
                                         slurp(kSphere).substr(slurp(kSphere).find("[[surface]]")));
  ASSERT_EQ(fastwake("run '" + g.string() + "' --quiet --out '" + (dir_ / "sets").string() + "'" + kSmall).code, 0);
  const Eigen::MatrixXd q = probes(dir_ / "sets");
  ASSERT_EQ(q.cols(), 3 + 20);
  EXPECT_DOUBLE_EQ(q(0, 1), 3.0);
  EXPECT_DOUBLE_EQ(q(0, 3), -3.0);
  EXPECT_DOUBLE_EQ(q(0, 6), 3.0);
  EXPECT_DOUBLE_EQ(q(1, 22), 3.0);
  for (Eigen::Index i = 0; i < q.cols(); ++i)
    EXPECT_LT((Eigen::Vector3d(q.col(i).tail<3>()) - sphere_flow(q.col(i).head<3>())).norm(), 4e-3) << "probe " << i;
}

TEST_F(ClosedCli, BadClosedBodyAndProbeInputIsExitCode2) {
  const std::string s = slurp(kSphere);
  struct Bad {
    std::string set, expect;
  };
  const std::vector<Bad> bad = {
      {"--set surface.0.closed=false", "key 'surface[0].closed': a sphere is a closed body"},
      {"--set surface.0.mesh=cube-sphere",
       "key 'surface[0].latitude_panels': belongs to mesh = \"lat-long\", not to this mesh (use cube_divisions)"},
      {"--set solver.gmres.matvec=fast", "key 'solver.gmres.matvec': expected one of \"dense\", \"fmm\""},
      {"--set solver.gmres.preconditioner=ilu", "key 'solver.gmres.preconditioner': expected one of"},
      {"--set solver.gmres.tolerance=0", "key 'solver.gmres.tolerance': expected a relative residual"},
      {"--set output.probes.radius=-1", "key 'output.probes.radius': expected a positive radius"},
      {"--set output.probes.type=cube", "key 'output.probes.type': expected one of \"points\""},
      {"--set output.probes=[[1,2]]", "key 'output.points': expected an array of points"},
  };
  for (const Bad& b : bad) {
    const Result r = fastwake("check '" + kSphere.string() + "' " + b.set);
    EXPECT_EQ(r.code, 2) << b.set << "\n" << r.err;
    EXPECT_HAS(r.err, b.expect);
  }
  // closed = true on a lifting surface, with file and line.
  const fs::path wing = write("w.toml", "[[surface]]\nspan = 4.0\nchord = 1.0\nclosed = true\n");
  const Result r = fastwake("check '" + wing.string() + "'");
  EXPECT_EQ(r.code, 2);
  EXPECT_HAS(r.err, wing.string() + ":4: key 'surface[0].closed': generator \"flat-plate\" makes an open (lifting) surface");
}

/// A cube sphere written as OBJ with every face's corners as separate vertices (jittered by
/// 1e-12), so that the import must merge them; `flip` reverses face `flip` (−1: none).
/// The sphere generator's cube-sphere mesh, the shape every mesh file below is written from.
fastwake::Mesh cube_sphere_mesh(int divisions) {
  fastwake::SphereParams p;
  p.mesh = fastwake::SphereMesh::CubeSphere;
  p.cube_divisions = divisions;
  return fastwake::make_sphere(p, "s", "s").mesh;
}

std::string cube_sphere_obj(int divisions, int flip = -1) {
  const fastwake::Mesh m = cube_sphere_mesh(divisions);
  std::ostringstream os;
  os.precision(17);
  os << "# cube sphere, unmerged\n";
  int v = 0;
  for (int f = 0; f < m.num_panels(); ++f) {
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector3d x = m.nodes.col(m.panels(k, f));
      os << "v " << x.x() + 1e-12 * ((v * 7) % 3 - 1) << " " << x.y() << " " << x.z() << "\n";
      ++v;
    }
    if (f == flip) os << "f " << v << " " << v - 1 << " " << v - 2 << " " << v - 3 << "\n";
    else os << "f " << v - 3 << "/1 " << v - 2 << "/1 " << v - 1 << "/1 " << v << "/1\n";
  }
  return os.str();
}

// An imported OBJ mesh with unmerged vertices gives the generator's solution (the same panels
// after merging), and bad meshes are rejected with the file and what is wrong.
TEST_F(ClosedCli, ObjImportMergesNodesAndChecksTheMesh) {
  write("sphere.obj", cube_sphere_obj(6));
  write("flipped.obj", cube_sphere_obj(6, 17));
  write("bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 zero\nf 1 2 3\n");
  const std::string head = "[freestream]\nvelocity = [1.0, 0.0, 0.0]\n[output]\nvtk = false\nprobes = [[1.5, 0.0, 0.0], [0.3, 0.2, 1.4]]\n";
  const fs::path gen = write("gen.toml", head + "[[surface]]\ngenerator = \"sphere\"\nmesh = \"cube-sphere\"\ncube_divisions = 6\n");
  const fs::path obj = write("obj.toml", head + "[[surface]]\ngenerator = \"mesh\"\nfile = \"sphere.obj\"\n");
  ASSERT_EQ(fastwake("run '" + gen.string() + "' --quiet --out '" + (dir_ / "gen").string() + "'").code, 0);
  const Result r = fastwake("run '" + obj.string() + "' --quiet --out '" + (dir_ / "obj").string() + "'");
  ASSERT_EQ(r.code, 0) << r.err;
  const Eigen::MatrixXd a = probes(dir_ / "gen"), b = probes(dir_ / "obj");
  ASSERT_EQ(b.cols(), 2);
  EXPECT_LT((a - b).norm(), 1e-8) << "the merged OBJ mesh is the generator's mesh";
  const auto sj = nlohmann::json::parse(slurp(dir_ / "obj" / "summary.json"));
  EXPECT_EQ(sj["bound_panels"], 6 * 36);

  const fs::path flipped = write("flipped.toml", head + "[[surface]]\nname = \"body\"\ngenerator = \"mesh\"\nfile = \"flipped.obj\"\n");
  const Result f = fastwake("check '" + flipped.string() + "'");
  EXPECT_EQ(f.code, 2);
  EXPECT_HAS(f.err, flipped.string() + ":9: key 'surface[0].file': closed surface 'body' (");
  EXPECT_HAS(f.err, "flipped.obj): inconsistent normals: 4 edges");
  const Result in = fastwake("check '" + obj.string() + "' --set surface.0.flip_normals=true");
  EXPECT_EQ(in.code, 2);
  EXPECT_HAS(in.err, "normals point into the body");
  const Result bad = fastwake("check '" + write("b.toml", head + "[[surface]]\ngenerator = \"mesh\"\nfile = \"bad.obj\"\n").string() + "'");
  EXPECT_EQ(bad.code, 2);
  EXPECT_HAS(bad.err, "bad.obj:3: expected 'v x y z' with three finite numbers");
  const Result missing = fastwake("check '" + obj.string() + "' --set surface.0.file=nope.obj");
  EXPECT_EQ(missing.code, 2);
  EXPECT_HAS(missing.err, "nope.obj: cannot open mesh file");
  const Result open = fastwake("check '" + obj.string() + "' --set surface.0.closed=false");
  EXPECT_EQ(open.code, 2);
  EXPECT_HAS(open.err, "the mesh is closed (no edge belongs to one panel only): closed = false needs an open patch");
}

/// The cube sphere's mesh as a Gmsh MSH 2.2 ASCII file (4-node quadrangles, element type 3).
std::string cube_sphere_msh(int divisions) {
  const fastwake::Mesh m = cube_sphere_mesh(divisions);
  std::ostringstream os;
  os.precision(17);
  os << "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n" << m.num_nodes() << "\n";
  for (int i = 0; i < m.num_nodes(); ++i) os << i + 1 << " " << m.nodes(0, i) << " " << m.nodes(1, i) << " " << m.nodes(2, i) << "\n";
  os << "$EndNodes\n$Elements\n" << m.num_panels() << "\n";
  for (int f = 0; f < m.num_panels(); ++f)
    os << f + 1 << " 3 2 1 1 " << m.panels(0, f) + 1 << " " << m.panels(1, f) + 1 << " " << m.panels(2, f) + 1 << " "
       << m.panels(3, f) + 1 << "\n";
  os << "$EndElements\n";
  return os.str();
}

/// The cube sphere's mesh as ASCII PLY (shared vertices, quads) or as ASCII STL and OBJ of its
/// triangles (each quad split into (0, 1, 2) and (0, 2, 3); STL repeats the vertices of every facet).
std::string cube_sphere_ply(int divisions) {
  const fastwake::Mesh m = cube_sphere_mesh(divisions);
  std::ostringstream os;
  os.precision(17);
  os << "ply\nformat ascii 1.0\nelement vertex " << m.num_nodes() << "\nproperty double x\nproperty double y\n"
     << "property double z\nelement face " << m.num_panels() << "\nproperty list uchar int vertex_indices\nend_header\n";
  for (int i = 0; i < m.num_nodes(); ++i) os << m.nodes(0, i) << " " << m.nodes(1, i) << " " << m.nodes(2, i) << "\n";
  for (int f = 0; f < m.num_panels(); ++f)
    os << "4 " << m.panels(0, f) << " " << m.panels(1, f) << " " << m.panels(2, f) << " " << m.panels(3, f) << "\n";
  return os.str();
}
std::string cube_sphere_triangles(int divisions, bool stl) {
  const fastwake::Mesh m = cube_sphere_mesh(divisions);
  std::ostringstream os;
  os.precision(17);
  if (stl) os << "solid sphere\n";
  int v = 0;
  for (int f = 0; f < m.num_panels(); ++f)
    for (const std::array<int, 3>& t : {std::array<int, 3>{0, 1, 2}, std::array<int, 3>{0, 2, 3}}) {
      const Eigen::Vector3d a = m.nodes.col(m.panels(t[0], f)), b = m.nodes.col(m.panels(t[1], f)), c = m.nodes.col(m.panels(t[2], f));
      const Eigen::Vector3d n = (b - a).cross(c - a).normalized();
      if (stl) {
        os << "facet normal " << n.x() << " " << n.y() << " " << n.z() << "\nouter loop\n";
        for (const Eigen::Vector3d& x : {a, b, c}) os << "vertex " << x.x() << " " << x.y() << " " << x.z() << "\n";
        os << "endloop\nendfacet\n";
      } else {
        for (const Eigen::Vector3d& x : {a, b, c}) os << "v " << x.x() << " " << x.y() << " " << x.z() << "\n";
        os << "f " << v + 1 << " " << v + 2 << " " << v + 3 << "\n";
        v += 3;
      }
    }
  if (stl) os << "endsolid sphere\n";
  return os.str();
}

// STL and PLY come through the Open Asset Import Library and MSH through Gmsh's API
// (core/mesh_io.hpp), and give the solution of the same panels read from OBJ or made by the
// generator: Assimp's to its single-precision coordinates (Debian's Assimp keeps floats, as binary
// STL itself does: 6e-8 relative), Gmsh's to rounding; a file they cannot read is refused with
// the file's name.
TEST_F(ClosedCli, StlPlyAndMshThroughTheirLibrariesGiveTheSamePanels) {
  write("sphere.ply", cube_sphere_ply(6));
  write("sphere.stl", cube_sphere_triangles(6, true));
  write("triangles.obj", cube_sphere_triangles(6, false));
  write("bad.stl", "solid broken\nfacet normal 0 0 1\nouter loop\nvertex 0 0\n");
  const std::string head = "[freestream]\nvelocity = [1.0, 0.0, 0.0]\n[output]\nvtk = false\nprobes = [[1.5, 0.0, 0.0], [0.3, 0.2, 1.4]]\n";
  auto run = [&](const std::string& tag, const std::string& surface) {
    const fs::path c = write(tag + ".toml", head + "[[surface]]\n" + surface);
    const Result r = fastwake("run '" + c.string() + "' --quiet --out '" + (dir_ / tag).string() + "'");
    EXPECT_EQ(r.code, 0) << tag << ": " << r.err;
    return probes(dir_ / tag);
  };
  const Eigen::MatrixXd gen = run("gen", "generator = \"sphere\"\nmesh = \"cube-sphere\"\ncube_divisions = 6\n");
  const Eigen::MatrixXd ply = run("ply", "generator = \"mesh\"\nfile = \"sphere.ply\"\n");
  const Eigen::MatrixXd obj = run("obj", "generator = \"mesh\"\nfile = \"triangles.obj\"\n");
  const Eigen::MatrixXd stl = run("stl", "generator = \"mesh\"\nfile = \"sphere.stl\"\n");
  EXPECT_EQ(nlohmann::json::parse(slurp(dir_ / "ply" / "summary.json"))["bound_panels"], 6 * 36);
  EXPECT_EQ(nlohmann::json::parse(slurp(dir_ / "stl" / "summary.json"))["bound_panels"], 2 * 6 * 36);
  EXPECT_LT((ply - gen).norm(), 1e-6 * gen.norm()) << "PLY quads against the generator's";
  EXPECT_LT((stl - obj).norm(), 1e-6 * obj.norm()) << "STL triangles, merged, against the same triangles from OBJ";
  EXPECT_GT((stl - gen).norm(), 1e-5 * gen.norm()) << "the triangles are another lattice than the quads";
  // Gmsh's own reader (libgmsh): double precision, the generator's panels to rounding.
  write("sphere.msh", cube_sphere_msh(6));
  const Eigen::MatrixXd msh = run("msh", "generator = \"mesh\"\nfile = \"sphere.msh\"\n");
  EXPECT_EQ(nlohmann::json::parse(slurp(dir_ / "msh" / "summary.json"))["bound_panels"], 6 * 36);
  EXPECT_LT((msh - gen).norm(), 1e-10 * gen.norm()) << "MSH quads against the generator's";
  write("bad.msh", "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n2\n1 0 0 0\n");
  const Result bad_msh = fastwake("check '" + write("badmsh.toml", head + "[[surface]]\ngenerator = \"mesh\"\nfile = \"bad.msh\"\n").string() + "'");
  EXPECT_EQ(bad_msh.code, 2);
  EXPECT_HAS(bad_msh.err, "bad.msh: ");
  const Result bad = fastwake("check '" + write("bad.toml", head + "[[surface]]\ngenerator = \"mesh\"\nfile = \"bad.stl\"\n").string() + "'");
  EXPECT_EQ(bad.code, 2);
  EXPECT_HAS(bad.err, "key 'surface[0].file': ");
  EXPECT_HAS(bad.err, "bad.stl: ");
}

// The rotor over the fuselage, coarsened: after two revolutions the tip vortices have passed the
// fuselage's top (z = −0.2) and nothing became non-finite.
TEST_F(ClosedCli, RotorWakePassingTheFuselageStaysFinite) {
  const fs::path c = fs::path(FASTWAKE_SOURCE_DIR) / "cases" / "fuselage" / "rotor-over-fuselage.toml";
  const Result r = fastwake("run '" + c.string() + "' --quiet --out '" + dir_.string() + "'" +
                            " --set simulation.revolutions=2 --set rotor.dpsi_deg=15 --set rotor.spanwise_panels=8"
                            " --set rotor.chordwise_panels=3 --set fuselage.axial_panels=20"
                            " --set fuselage.circumferential_panels=12 --set output.every=1000 --set output.vtk_format=ascii");
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream loads(dir_ / "loads.csv");
  std::string line;
  std::getline(loads, line);
  EXPECT_HAS(line, "fuselage.CFz");
  int rows = 0;
  while (std::getline(loads, line)) {
    ++rows;
    std::stringstream ss(line);
    for (std::string f; std::getline(ss, f, ',');) ASSERT_TRUE(std::isfinite(std::stod(f))) << "row " << rows << ": " << line;
  }
  EXPECT_EQ(rows, 49);
  const auto sj = nlohmann::json::parse(slurp(dir_ / "summary.json"));
  EXPECT_FALSE(sj["solver"]["rigid"].get<bool>());
  EXPECT_GT(sj["solver"]["factorizations"].get<int>(), 40);
  // The wake at the last step reaches below the fuselage's top.
  const std::string vtp = slurp(dir_ / "vtk" / "rotor.blade0_wake_000048.vtp");
  const auto p0 = vtp.find("format=\"ascii\">\n") + 16, p1 = vtp.find("</DataArray></Points>");
  std::stringstream pts(vtp.substr(p0, p1 - p0));
  double x, y, z, zmin = 1e9;
  while (pts >> x >> y >> z) {
    ASSERT_TRUE(std::isfinite(x) && std::isfinite(y) && std::isfinite(z));
    zmin = std::min(zmin, z);
  }
  EXPECT_LT(zmin, -0.2) << "the wake should have passed the fuselage's top";
}

TEST_F(ClosedCli, BodyOfRevolutionCaseWithBothSolvers) {
  const fs::path c = fs::path(FASTWAKE_SOURCE_DIR) / "cases" / "fuselage" / "body-of-revolution.toml";
  const std::string small = " --set fuselage.axial_panels=24 --set fuselage.circumferential_panels=16 --set output.vtk=false";
  ASSERT_EQ(fastwake("run '" + c.string() + "' --quiet --out '" + (dir_ / "lu").string() + "'" + small).code, 0);
  ASSERT_EQ(fastwake("run '" + c.string() + "' --quiet --out '" + (dir_ / "gm").string() + "'" + small +
                     " --set solver.linear=gmres --set solver.gmres.tolerance=1e-12").code, 0);
  const Eigen::MatrixXd a = probes(dir_ / "lu"), b = probes(dir_ / "gm");
  ASSERT_EQ(a.cols(), 61);
  EXPECT_LT((a.bottomRows(3) - b.bottomRows(3)).norm() / a.bottomRows(3).norm(), 1e-9);
  // Far up- and downstream of the body the flow is the free stream again.
  EXPECT_NEAR(a(3, 0), 1.0, 0.02);
  EXPECT_NEAR(a(3, 60), 1.0, 0.02);
}

// Unsteady GMRES (from the previous step's solution) against the pinned LU on the rotor over the
// fuselage: the same loads at every step, with few products per step.
TEST_F(ClosedCli, UnsteadyGmresMatchesLu) {
  const fs::path c = fs::path(FASTWAKE_SOURCE_DIR) / "cases" / "fuselage" / "rotor-over-fuselage.toml";
  const std::string small = " --set simulation.revolutions=1 --set rotor.dpsi_deg=20 --set rotor.spanwise_panels=6"
                            " --set rotor.chordwise_panels=2 --set fuselage.axial_panels=12"
                            " --set fuselage.circumferential_panels=8 --set output.vtk=false";
  ASSERT_EQ(fastwake("run '" + c.string() + "' --quiet --out '" + (dir_ / "lu").string() + "'" + small).code, 0);
  ASSERT_EQ(fastwake("run '" + c.string() + "' --quiet --out '" + (dir_ / "gm").string() + "'" + small +
                     " --set solver.linear=gmres --set solver.gmres.tolerance=1e-12").code, 0);
  auto table = [](const fs::path& f) {
    std::ifstream in(f);
    std::string line;
    std::getline(in, line);
    std::vector<std::vector<double>> rows;
    while (std::getline(in, line)) {
      std::stringstream ss(line);
      rows.emplace_back();
      for (std::string x; std::getline(ss, x, ',');) rows.back().push_back(std::stod(x));
    }
    return rows;
  };
  const auto a = table(dir_ / "lu" / "loads.csv"), b = table(dir_ / "gm" / "loads.csv");
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(a.size(), 19u);
  double scale = 0;
  for (const auto& r : a)
    for (double v : r) scale = std::max(scale, std::abs(v));
  for (size_t i = 0; i < a.size(); ++i)
    for (size_t k = 2; k < a[i].size(); ++k)
      EXPECT_NEAR(b[i][k], a[i][k], 1e-9 * std::max(1.0, std::abs(a[i][k])) + 1e-12) << "step " << i << " column " << k;
  const auto sj = nlohmann::json::parse(slurp(dir_ / "gm" / "summary.json"));
  EXPECT_TRUE(sj["solver"]["gmres"]["converged"].get<bool>());
  EXPECT_EQ(sj["solver"]["gmres"]["solves"], 19);
  EXPECT_LT(sj["solver"]["gmres"]["max_iterations_used"].get<int>(), 60);
}

}  // namespace
