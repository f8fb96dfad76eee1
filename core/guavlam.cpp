#include "core/guavlam.hpp"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "core/case.hpp"
#include "core/kinematics.hpp"

namespace fastwake {

namespace {

/// A file as GUAVLAM reads it: whitespace-separated tokens, lines holding '!' dropped as comments.
class Tokens {
 public:
  explicit Tokens(std::filesystem::path file) : file_(std::move(file)) {
    std::ifstream in(file_);
    if (!in) throw InputError(file_.string() + ": cannot open the file");
    std::string line;
    for (int n = 1; std::getline(in, line); ++n) {
      if (line.find('!') != std::string::npos) continue;
      std::istringstream ss(line);
      for (std::string w; ss >> w;) tokens_.push_back({w, n});
      last_line_ = n;
    }
  }
  const std::filesystem::path& file() const { return file_; }
  bool done() const { return pos_ == tokens_.size(); }
  int line() const { return done() ? last_line_ : tokens_[pos_].line; }

  [[noreturn]] void fail(int line, const std::string& what) const {
    throw InputError(file_.string() + ":" + std::to_string(line) + ": " + what);
  }
  const std::string& next(const std::string& what) {
    if (done()) fail(last_line_, "the file ends where " + what + " was expected");
    return tokens_[pos_++].text;
  }
  /// The rest of the current token's line, joined by single spaces (a name may hold spaces).
  std::string rest_of_line(const std::string& what) {
    const int l = line();
    std::string s = next(what);
    while (!done() && tokens_[pos_].line == l) s += " " + tokens_[pos_++].text;
    return unquoted(s);
  }
  long integer(const std::string& what, long lo, long hi) {
    const int l = line();
    const std::string& w = next(what);
    char* end = nullptr;
    const long v = std::strtol(w.c_str(), &end, 10);
    if (w.empty() || *end != '\0') fail(l, "expected " + what + " (a whole number), found '" + w + "'");
    if (v < lo || v > hi)
      fail(l, what + " is " + w + ", expected " + (hi == lo ? std::to_string(lo) : std::to_string(lo) + " to " + std::to_string(hi)));
    return v;
  }
  double real(const std::string& what) {
    const int l = line();
    std::string w = next(what);
    std::string c = w;
    std::replace_if(c.begin(), c.end(), [](char ch) { return ch == 'd' || ch == 'D'; }, 'e');  // Fortran D exponents
    char* end = nullptr;
    const double v = std::strtod(c.c_str(), &end);
    if (c.empty() || *end != '\0' || !std::isfinite(v) || std::isalpha(static_cast<unsigned char>(c[0])))
      fail(l, "expected " + what + " (a finite number), found '" + w + "'");
    return v;
  }
  bool logical(const std::string& what) {
    const int l = line();
    const std::string& given = next(what);
    std::string w = given;
    std::transform(w.begin(), w.end(), w.begin(), [](unsigned char ch) { return static_cast<char>(std::toupper(ch)); });
    if (w == "T" || w == ".TRUE." || w == "TRUE" || w == ".T.") return true;
    if (w == "F" || w == ".FALSE." || w == "FALSE" || w == ".F.") return false;
    fail(l, "expected " + what + " (T or F), found '" + given + "'");
  }
  std::string word(const std::string& what) { return unquoted(next(what)); }

 private:
  static std::string unquoted(std::string s) {
    if (s.size() >= 2 && (s.front() == '\'' || s.front() == '"') && s.back() == s.front()) s = s.substr(1, s.size() - 2);
    return s;
  }
  struct Token {
    std::string text;
    int line;
  };
  std::filesystem::path file_;
  std::vector<Token> tokens_;
  size_t pos_ = 0;
  int last_line_ = 0;
};

/// A LOCMAT panel's nodes in order with repeats dropped (a repeated node makes a triangle).
std::vector<int> distinct_corners(const Quads& panels, int p) {
  std::vector<int> c;
  for (int k = 0; k < 4; ++k)
    if (std::find(c.begin(), c.end(), panels(k, p)) == c.end()) c.push_back(panels(k, p));
  return c;
}

std::filesystem::path beside(const std::filesystem::path& control, const std::string& name) {
  const std::filesystem::path p(name);
  return p.is_relative() ? control.parent_path() / p : p;
}

Points read_points(Tokens& t, const std::string& block, int n) {
  Points p(3, n);
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) p(k, i) = t.real(block + " value " + std::to_string(3 * i + k + 1));
  return p;
}

std::vector<int> read_ints(Tokens& t, const std::string& block, int n, long lo, long hi) {
  std::vector<int> v(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) v[static_cast<size_t>(i)] = static_cast<int>(t.integer(block + " entry " + std::to_string(i + 1), lo, hi));
  return v;
}

void skip_reals(Tokens& t, const std::string& block, long n) {
  for (long i = 0; i < n; ++i) t.real(block + " value " + std::to_string(i + 1));
}

Vec3 read_vec3(Tokens& t, const std::string& block) {
  Vec3 v;
  for (int k = 0; k < 3; ++k) v(k) = t.real(block + " component " + std::to_string(k + 1));
  return v;
}

GuavlamWake read_wake(const std::filesystem::path& file, const GuavlamBody& body) {
  Tokens t(file);
  GuavlamWake w;
  w.file = file;
  w.start = static_cast<int>(t.integer("START (the step the wake starts at)", 0, 100000000));
  const int nen_line = t.line();
  w.nen = static_cast<int>(t.integer("NEN (trailing-edge nodes)", 2, 100000000));
  const int nep_line = t.line();
  w.nep = static_cast<int>(t.integer("NEP (trailing-edge panels)", 1, 100000000));
  w.nvs = static_cast<int>(t.integer("NVS (trailing-edge vortex segments, -1: computed)", -1, 100000000));
  const int ncorners = static_cast<int>(t.integer("the number of corners", 1, 100000000));
  std::set<std::string> seen;
  while (!t.done()) {
    const int l = t.line();
    const std::string block = t.word("a block name");
    if (!seen.insert(block).second) t.fail(l, "block " + block + " is given twice");
    if (block == "TEWAKEI") w.tewakei = read_ints(t, block, w.nep, 1, w.nep);
    else if (block == "CORNERS") w.corners = read_ints(t, block, ncorners, 1, 100000000);
    else if (block == "CORMAP") w.cormap = read_ints(t, block, ncorners, 1, 100000000);
    else if (block == "TELSSI") w.telssi = read_ints(t, block, w.nep, 1, body.np);
    else if (block == "TELSNI") w.telsni = read_ints(t, block, w.nen, 1, body.nn);
    else if (block == "ROOT") w.root = t.logical("ROOT");
    else if (block == "NODESXYZ" || block == "LOOPG" || block == "VORTEXG" || block == "VORTEXP" || block == "VORTEXC")
      t.fail(l, "block " + block + " holds a restart's wake state, which is not imported (import the case from its first "
                "step; FastWake restarts its own runs from output.checkpoint_every)");
    else
      t.fail(l, "unknown block '" + block + "' (a .wake file has TEWAKEI, CORNERS, CORMAP, TELSSI, TELSNI and ROOT)");
  }
  for (const char* required : {"CORNERS", "CORMAP", "TEWAKEI", "TELSSI", "TELSNI"})
    if (!seen.count(required)) t.fail(t.line(), std::string("block ") + required + " is missing (required in a .wake file)");
  if (w.corners != w.cormap)
    t.fail(t.line(), "CORMAP maps corner nodes elsewhere: that sheds wing-tip vorticity, which FastWake does not (its wakes "
                     "leave the trailing edge only); CORMAP must equal CORNERS");
  if (!w.root)
    t.fail(t.line(), "ROOT is F: a wake without its root vortex is not imported (FastWake's wake.root_vortex acts on its "
                     "rotor blades only)");
  // The trailing edge the wake claims must be the one the body's NBMAT marks.
  std::set<int> te_panels, te_nodes;
  for (int p : body.trailing_edge_panels) {
    te_panels.insert(p + 1);
    te_nodes.insert(body.panels(0, p) + 1);
    te_nodes.insert(body.panels(1, p) + 1);
  }
  if (w.nep != static_cast<int>(te_panels.size()))
    t.fail(nep_line, "NEP is " + std::to_string(w.nep) + " but " + body.file.filename().string() + "'s NBMAT marks " +
                         std::to_string(te_panels.size()) + " trailing-edge panels (aft neighbour -1)");
  if (w.nen != static_cast<int>(te_nodes.size()))
    t.fail(nen_line, "NEN is " + std::to_string(w.nen) + " but the " + std::to_string(te_panels.size()) +
                         " trailing-edge panels have " + std::to_string(te_nodes.size()) + " aft nodes");
  if (std::set<int>(w.telssi.begin(), w.telssi.end()) != te_panels)
    t.fail(t.line(), "TELSSI does not list the trailing-edge panels of " + body.file.filename().string() +
                         " (those whose NBMAT aft neighbour is -1)");
  if (std::set<int>(w.telsni.begin(), w.telsni.end()) != te_nodes)
    t.fail(t.line(), "TELSNI does not list the aft nodes of the trailing-edge panels of " + body.file.filename().string());
  return w;
}

GuavlamBody read_geom(const std::filesystem::path& file, const std::filesystem::path& control, int groups) {
  Tokens t(file);
  GuavlamBody b;
  b.file = file;
  b.np = static_cast<int>(t.integer("NP (the number of panels)", 1, 100000000));
  b.nn = static_cast<int>(t.integer("NN (the number of nodes)", 3, 400000000));
  b.nvs = static_cast<int>(t.integer("NVS (the number of vortex segments)", 0, 400000000));
  std::set<std::string> seen;
  std::optional<Points> nodes_xyz;
  std::string wake_name;
  int wake_line = 0, coordsys_line = 0, nodesxyz_line = 0;
  while (!t.done()) {
    const int l = t.line();
    const std::string block = t.word("a block name");
    if (!seen.insert(block).second) t.fail(l, "block " + block + " is given twice");
    if (block == "NODESLOC") b.nodes = read_points(t, block, b.nn);
    else if (block == "NODESXYZ") nodes_xyz = read_points(t, block, b.nn), nodesxyz_line = l;
    else if (block == "LOCMAT" || block == "NBMAT") {
      const bool loc = block == "LOCMAT";
      Quads& q = loc ? b.panels : b.neighbours;
      q.resize(4, b.np);
      for (int p = 0; p < b.np; ++p)
        for (int k = 0; k < 4; ++k) {
          const std::string what = block + " entry " + std::to_string(4 * p + k + 1) + " (panel " + std::to_string(p + 1) + ")";
          const int vl = t.line();
          const long v = loc ? t.integer(what, 1, b.nn) : t.integer(what, -2, b.np);
          if (!loc && v == 0) t.fail(vl, what + " is 0: a neighbour is a panel (1 to NP), -1 (trailing edge) or -2 (free edge)");
          q(k, p) = static_cast<int>(loc ? v - 1 : v);
        }
    } else if (block == "COORDSYS") {
      coordsys_line = l;
      for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r) b.coordsys(r, c) = t.real("COORDSYS value " + std::to_string(3 * c + r + 1));
    } else if (block == "ORIGIN") b.origin = read_vec3(t, block);
    else if (block == "VEL") b.velocity = read_vec3(t, block);
    else if (block == "WVEL") b.omega = read_vec3(t, block);
    else if (block == "EANGLES") b.angles = read_vec3(t, block);
    else if (block == "BLUFF") b.bluff = t.logical(block);
    else if (block == "CORE") {
      b.core = t.real(block);
      if (*b.core < 0) t.fail(l, "CORE is negative");
    } else if (block == "GROUP") {
      b.group = static_cast<int>(t.integer(block, 0, 100000));
      if (b.group > groups)
        t.fail(l, "GROUP " + std::to_string(b.group) + " but the CaseControl announces " + std::to_string(groups) + " groups");
    }
    else if (block == "SLOW") b.slow = static_cast<int>(t.integer("SLOW (slow-start steps)", 0, 1000000));
    else if (block == "WAKE") wake_name = t.word("the .wake file's name"), wake_line = l;
    else if (block == "ZONES") {
      const long n = t.integer("the number of zones", 1, 2);
      for (long k = 0; k < n; ++k) t.word("a zone name");
    } else if (block == "VORTEX") skip_reals(t, block, 7L * b.nvs);
    else if (block == "CPXYZ" || block == "CPUVW" || block == "NORMAL" || block == "MVEL") skip_reals(t, block, 3L * b.np);
    else if (block == "GAMMAS") skip_reals(t, block, 4L * b.np);
    else if (block == "AREA" || block == "OLDG" || block == "NEWG" || block == "LOAD") skip_reals(t, block, b.np);
    else if (!block.empty() && (std::isdigit(static_cast<unsigned char>(block[0])) || block[0] == '-' || block[0] == '.'))
      t.fail(l, "expected a block name, found the number '" + block + "' (the block before it has more values than it should)");
    else
      t.fail(l, "unknown block '" + block +
                    "' (a .geom file has COORDSYS, ORIGIN, VEL, WVEL, EANGLES, NODESLOC, NODESXYZ, LOCMAT, NBMAT, BLUFF, CORE, "
                    "GROUP, SLOW, WAKE, ZONES and the restart blocks VORTEX, CPXYZ, CPUVW, NORMAL, AREA, MVEL, GAMMAS, OLDG, "
                    "NEWG, LOAD)");
  }
  for (const char* required : {"COORDSYS", "ORIGIN", "VEL", "WVEL", "EANGLES", "NODESLOC", "LOCMAT", "NBMAT"})
    if (!seen.count(required)) t.fail(t.line(), std::string("block ") + required + " is missing (required in a .geom file)");

  // Panels: four distinct corners, or three (a repeated corner: a triangle).
  for (int p = 0; p < b.np; ++p) {
    const std::vector<int> c = distinct_corners(b.panels, p);
    if (c.size() < 3) t.fail(t.line(), "LOCMAT: panel " + std::to_string(p + 1) + " has fewer than 3 distinct nodes");
    if (c.size() == 3 && !b.bluff) t.fail(t.line(), "LOCMAT: panel " + std::to_string(p + 1) + " of a lifting body is a triangle");
  }
  // The body axes: COORDSYS must be the axes EANGLES gives, NODESXYZ the nodes placed by them.
  const Mat3 C = euler312(b.angles(0), b.angles(1), b.angles(2));
  if (!((b.coordsys - C).cwiseAbs().maxCoeff() <= 1e-6))
    t.fail(coordsys_line, "COORDSYS is not the body axes of EANGLES (the 3-1-2 angles about Z, X', Y'' in radians give the "
                          "columns " + [&] {
                            std::ostringstream os;
                            os << C.col(0).transpose() << " / " << C.col(1).transpose() << " / " << C.col(2).transpose();
                            return os.str();
                          }() + ")");
  if (nodes_xyz) {
    const Points placed = (C * b.nodes).colwise() + b.origin;
    const double size = std::max(1.0, placed.cwiseAbs().maxCoeff());
    Eigen::Index worst = 0;
    const double err = (placed - *nodes_xyz).colwise().norm().maxCoeff(&worst);
    if (!(err <= 1e-6 * size))
      t.fail(nodesxyz_line, "NODESXYZ node " + std::to_string(worst + 1) + " is " + std::to_string(err) +
                                " away from ORIGIN + C(EANGLES) NODESLOC: the inertial and body-axes nodes disagree");
  }
  for (int p = 0; p < b.np; ++p)
    if (b.neighbours(0, p) == -1) b.trailing_edge_panels.push_back(p);
  if (b.bluff && !wake_name.empty()) t.fail(wake_line, "a BLUFF (closed) body sheds no wake; leave out WAKE or set BLUFF F");
  if (!b.bluff && wake_name.empty())
    t.fail(t.line(), "an open body without a WAKE: FastWake's open surfaces shed a wake (give WAKE) and closed ones are BLUFF T");
  if (!wake_name.empty()) {
    if (b.trailing_edge_panels.empty())
      t.fail(wake_line, "a WAKE is given but NBMAT marks no trailing edge (no panel has aft neighbour -1)");
    b.wake = read_wake(beside(control, wake_name), b);
  }
  return b;
}

std::string num(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  std::string s = buf;
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}
std::string vec(const Vec3& v) {
  std::ostringstream os;
  os << '[' << num(v(0)) << ", " << num(v(1)) << ", " << num(v(2)) << ']';
  return os.str();
}
std::string quoted(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    o += c;
  }
  return o + "\"";
}

}  // namespace

GuavlamCase read_guavlam(const std::filesystem::path& case_control) {
  Tokens t(case_control);
  GuavlamCase g;
  g.file = case_control;
  const int nbodies = static_cast<int>(t.integer("the number of bodies (geometries)", 1, 100000));
  g.zones = static_cast<int>(t.integer("the number of zones", 0, 1000000));
  g.groups = static_cast<int>(t.integer("the number of groups", 0, 100000));
  const int final_line = t.line();
  g.final_step = static_cast<int>(t.integer("the final time step", -1, 100000000));
  const int start_line = t.line();
  g.start_step = static_cast<int>(t.integer("the initial time step", 0, 100000000));
  if (g.final_step == -1)
    t.fail(final_line, "the final step is -1: this is a restart CaseControl written by GUAVLAM; set the final step");
  if (g.start_step != 0)
    t.fail(start_line, "the initial step is " + std::to_string(g.start_step) +
                           ": a restart of a GUAVLAM run is not imported (import the case from step 0; FastWake restarts its "
                           "own runs from output.checkpoint_every)");
  if (g.final_step < g.start_step) t.fail(final_line, "the final step is before the initial step");
  const int dt_line = t.line();
  g.dt = t.real("the time step dt");
  if (!(g.dt > 0)) t.fail(dt_line, "the time step dt must be positive");
  const int core_line = t.line();
  g.core = t.real("the vortex core radius");
  if (g.core < 0) t.fail(core_line, "the vortex core radius is negative");
  g.freestream = read_vec3(t, "the free-stream velocity");
  g.name = t.rest_of_line("the output name");
  std::set<std::string> names;
  for (int i = 0; i < nbodies; ++i) {
    const int l = t.line();
    const std::string geom = t.word("the .geom file of body " + std::to_string(i + 1) + " of " + std::to_string(nbodies));
    const std::filesystem::path path = beside(case_control, geom);
    if (!std::filesystem::exists(path)) t.fail(l, "the .geom file '" + geom + "' does not exist (looked for " + path.string() + ")");
    g.bodies.push_back(read_geom(path, case_control, g.groups));
  }
  if (!t.done()) t.fail(t.line(), "more lines than the " + std::to_string(nbodies) + " .geom files line 1 announces");
  int start = -1;
  for (const GuavlamBody& b : g.bodies)
    if (b.wake) {
      if (start >= 0 && b.wake->start != start)
        throw InputError(b.wake->file.string() + ":1: START is " + std::to_string(b.wake->start) + " but another wake starts at " +
                         std::to_string(start) + ": FastWake starts every wake at one step (wake.start_step)");
      start = b.wake->start;
    }
  return g;
}

FastWakeImport to_fastwake(const GuavlamCase& g) {
  FastWakeImport out;
  std::ostringstream toml;
  toml << "# FastWake case imported from the GUAVLAM case " << g.file.filename().string() << " by `fastwake import-guavlam`.\n"
       << "# GUAVLAM's own settings: mesh-coincident rings, explicit Euler convection, the Vatistas n = 2 core.\n\n"
       << "[simulation]\nname = " << quoted(g.name.empty() ? std::string("guavlam") : g.name) << "\ntype = \"unsteady\"\n"
       << "dt = " << num(g.dt) << "\nsteps = " << g.steps() << "\n\n"
       << "[freestream]\nvelocity = " << vec(g.freestream) << "\n\n"
       << "# GUAVLAM's coefficients: forces over (1/2) rho 1^2 1, moments over that times 1\n"
       << "# (a rotor of R = 1, Omega = 1 has CT = CFz / (2 pi)).\n"
       << "[reference]\nvelocity = 1.0\narea = 1.0\nlength = 1.0\n\n"
       << "[solver]\nlattice = \"mesh\"\nconvection = \"euler\"\ncore_model = \"vatistas\"\nvatistas_n = 2\n"
       << "core_radius = " << num(g.core) << "\n\n";
  int start = 0;
  for (const GuavlamBody& b : g.bodies)
    if (b.wake) start = b.wake->start;
  if (start > 0) toml << "[wake]\nstart_step = " << start << "\n\n";
  std::set<std::string> used;
  for (size_t i = 0; i < g.bodies.size(); ++i) {
    const GuavlamBody& b = g.bodies[i];
    std::string name = b.file.stem().string();
    for (int k = 2; used.count(name); ++k) name = b.file.stem().string() + "_" + std::to_string(k);
    used.insert(name);
    if (b.core && std::abs(*b.core - g.core) > 1e-12 * std::max(1.0, g.core))
      out.notes.push_back(b.file.filename().string() + ": CORE " + num(*b.core) + " differs from the case's core radius " +
                          num(g.core) + "; FastWake uses one core radius (solver.core_radius), the case's");
    constexpr double deg = 180.0 / kPi;
    toml << "[[frame]]\nname = " << quoted(name) << "\norigin = " << vec(b.origin)
         << "\norientation_deg = " << vec(b.angles * deg) << "\nvelocity = " << vec(b.velocity) << "\nomega = " << vec(b.omega)
         << "\n";
    if (b.slow > 1) toml << "slow_start_steps = " << b.slow << "\n";
    toml << "\n[[surface]]\nname = " << quoted(name) << "\n";
    if (b.group > 0) toml << "group = \"group" << b.group << "\"\n";
    toml << "frame = " << quoted(name) << "\ngenerator = \"mesh\"\nfile = " << quoted(name + ".obj") << "\n"
         << "closed = " << (b.bluff ? "true" : "false") << "\n\n";
    // A closed body's faces must walk counter-clockwise seen from outside (FastWake's convention,
    // docs/cli.md "Panels and rings"): a LOCMAT whose enclosed volume comes out negative is reversed.
    bool reverse = false;
    if (b.bluff) {
      double volume = 0;
      for (int p = 0; p < b.np; ++p)
        for (int k = 1; k + 1 < 4; ++k)
          volume += b.nodes.col(b.panels(0, p)).dot(b.nodes.col(b.panels(k, p)).cross(b.nodes.col(b.panels(k + 1, p)))) / 6.0;
      reverse = volume < 0;
      if (reverse)
        out.notes.push_back(b.file.filename().string() + ": LOCMAT walks the panels clockwise seen from outside (normals into " +
                            "the body); " + name + ".obj has them reversed");
    }
    std::ostringstream obj;
    obj << "# GUAVLAM body " << b.file.filename().string() << " in its body axes (NODESLOC, LOCMAT" << (reverse ? ", reversed" : "")
        << ")";
    obj << (b.wake ? "; the l record is its trailing edge (NBMAT -1)\n" : "\n");
    for (int n = 0; n < b.nn; ++n) obj << "v " << num(b.nodes(0, n)) << " " << num(b.nodes(1, n)) << " " << num(b.nodes(2, n)) << "\n";
    for (int p = 0; p < b.np; ++p) {
      obj << "f";
      std::vector<int> c = distinct_corners(b.panels, p);
      if (reverse) std::reverse(c.begin(), c.end());
      for (int n : c) obj << " " << n + 1;
      obj << "\n";
    }
    for (int p : b.trailing_edge_panels) obj << "l " << b.panels(0, p) + 1 << " " << b.panels(1, p) + 1 << "\n";
    out.meshes.emplace_back(name + ".obj", obj.str());
  }
  for (const std::string& n : out.notes) toml << "# note: " << n << "\n";
  out.toml = toml.str();
  return out;
}

std::filesystem::path import_guavlam(const std::filesystem::path& case_control, const std::filesystem::path& out_dir,
                                     std::vector<std::string>* notes) {
  const FastWakeImport im = to_fastwake(read_guavlam(case_control));
  namespace fs = std::filesystem;
  // Written to a scratch folder beside the target, read back, then moved into place.
  const fs::path target = out_dir.empty() ? fs::path(".") : out_dir;
  fs::create_directories(target.parent_path().empty() ? fs::path(".") : target.parent_path());
  const fs::path scratch = target.parent_path() / (target.filename().string() + ".import-" + std::to_string(::getpid()));
  fs::remove_all(scratch);
  fs::create_directories(scratch);
  auto put = [&](const std::string& name, const std::string& text) {
    std::ofstream o(scratch / name);
    o << text;
    if (!o) throw std::runtime_error("cannot write " + (scratch / name).string());
  };
  try {
    put("case.toml", im.toml);
    for (const auto& [name, text] : im.meshes) put(name, text);
    read_case(scratch / "case.toml");
  } catch (const InputError& e) {
    fs::remove_all(scratch);
    std::string msg = e.what();
    const std::string prefix = scratch.string() + "/";
    for (size_t at; (at = msg.find(prefix)) != std::string::npos;) msg.erase(at, prefix.size());
    throw InputError(case_control.string() + ": the imported case is not a valid FastWake case: " + msg);
  } catch (...) {
    fs::remove_all(scratch);
    throw;
  }
  fs::create_directories(target);
  for (const auto& [name, text] : im.meshes) fs::rename(scratch / name, target / name);
  fs::rename(scratch / "case.toml", target / "case.toml");
  fs::remove_all(scratch);
  if (notes) *notes = im.notes;
  return target / "case.toml";
}

}  // namespace fastwake
