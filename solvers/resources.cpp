#include "solvers/resources.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "core/intersections.hpp"
#include "core/kinematics.hpp"
#include "solvers/configuration.hpp"
#include "solvers/unsteady.hpp"

namespace fastwake {

namespace {

/// Bytes per wake segment at the last step: the measured peak RSS per segment of the long-wake
/// case (1.70 kB at 1.1e5 and 1.87 kB at 2.2e5 segments, docs/performance.md), rounded up.
constexpr double kBytesPerWakeSegment = 2048;
/// The program with its libraries and a small case: the default case peaks at 71 MB in all (`/usr/bin/time -v`).
constexpr double kProgramBytes = 64.0 * 1048576;

/// Panels of a surface, and the spanwise panels of each wake-shedding trailing edge it has.
void count(const SurfaceSpec& s, long& panels, std::vector<long>& edges) {
  switch (s.generator) {
    case Generator::FlatPlate:
      panels += static_cast<long>(s.plate.chordwise_panels) * s.plate.spanwise_panels;
      edges.push_back(s.plate.spanwise_panels);
      return;
    case Generator::Rotor: {
      const RotorParams& p = s.rotor.params;
      panels += static_cast<long>(p.blades) * p.chordwise_panels * p.spanwise_panels;
      for (int b = 0; b < p.blades; ++b) edges.push_back(p.spanwise_panels);
      return;
    }
    case Generator::Sphere:
      panels += s.sphere.num_panels();
      return;
    case Generator::Fuselage:
      panels += static_cast<long>(s.fuselage.axial_panels) * s.fuselage.circumferential_panels;
      return;
    case Generator::Mesh:
      panels += s.imported.num_panels();
      if (s.lifting_mesh) edges.push_back(s.lifting_mesh->grid->spanwise);
      return;
  }
}

double read_number(const std::string& file, const std::string& key) {
  std::ifstream in(file);
  std::string k;
  for (std::string line; std::getline(in, line);) {
    std::istringstream ss(line);
    double v = 0;
    if (ss >> k && k == key && ss >> v) return v;
  }
  return 0;
}

}  // namespace

std::string format_bytes(double b) {
  const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB"};
  int u = 0;
  while (b >= 1024 && u < 4) {
    b /= 1024;
    ++u;
  }
  char buf[48];
  if (b >= 1e6) std::snprintf(buf, sizeof buf, "%.1e %s", b, units[u]);
  else std::snprintf(buf, sizeof buf, b < 10 ? "%.1f %s" : "%.0f %s", b, units[u]);
  return buf;
}

std::string ResourceEstimate::describe() const {
  std::ostringstream os;
  os << "about " << format_bytes(total()) << ": ";
  if (matrix_bytes > 0) os << "influence matrix " << format_bytes(matrix_bytes) << " (" << bound_panels << " bound panels), ";
  else os << bound_panels << " bound panels without a dense matrix, ";
  os << "wake " << format_bytes(wake_bytes) << " (" << wake_segments << " segments at the last step), program and surfaces "
     << format_bytes(base_bytes);
  return os.str();
}

ResourceEstimate estimate_resources(const CaseSpec& c) {
  ResourceEstimate e;
  std::vector<long> edges;
  for (const SurfaceSpec& s : c.surfaces) count(s, e.bound_panels, edges);
  const double n = static_cast<double>(e.bound_panels);
  // LU keeps the assembled matrix and its factors (two N x N); GMRES with the dense product the
  // matrix alone; GMRES through the FMM no dense matrix.
  const double matrices = c.linear == LinearSolverKind::Lu ? 2 : c.gmres_matvec == GmresMatvec::Dense ? 1 : 0;
  e.matrix_bytes = matrices * 8.0 * n * n;
  long rows = 1;
  if (c.type == SimulationType::Unsteady) {
    const TimeSettings t = resolve_time(c);
    rows = c.wake_max_rows > 0 ? std::min<long>(t.steps, c.wake_max_rows) : t.steps;
  }
  for (long ns : edges) e.wake_segments += rows * (2 * ns + 1);
  e.wake_bytes = kBytesPerWakeSegment * static_cast<double>(e.wake_segments);
  // The surfaces: nodes, rings, lattices and loads, about 1 kB per panel.
  e.base_bytes = kProgramBytes + 1024.0 * n;
  return e;
}

double memory_limit(const CaseSpec& c, std::string& source) {
  if (c.max_memory) {
    source = "simulation.max_memory";
    return *c.max_memory;
  }
  double avail = 1024.0 * read_number("/proc/meminfo", "MemAvailable:");
  source = "the memory this machine has available";
  std::ifstream cg("/sys/fs/cgroup/memory.max");
  std::string max;
  if (cg >> max && max != "max") {
    const double limit = std::atof(max.c_str());
    double used = 0;
    std::ifstream("/sys/fs/cgroup/memory.current") >> used;
    if (limit > 0 && (avail <= 0 || limit - used < avail)) {
      avail = limit - used;
      source = "the memory this process's cgroup allows";
    }
  }
  if (!(avail > 0)) {
    source = "no limit known (set simulation.max_memory)";
    return INFINITY;
  }
  return avail;
}

void check_case_limits(const CaseSpec& c) {
  check_memory(c);
  check_geometry(c, build_configuration(c));
}

void check_memory(const CaseSpec& c, int processes_here) {
  const ResourceEstimate e = estimate_resources(c);
  std::string source;
  double limit = memory_limit(c, source);
  if (processes_here > 1 && !c.max_memory) {  // every process of an MPI run holds the whole state
    limit /= processes_here;
    source += ", shared by the " + std::to_string(processes_here) + " processes of this run on it";
  }
  if (e.total() > limit) {
    std::string advice;
    if (e.matrix_bytes > e.wake_bytes)
      advice = "fewer panels, or solver.linear = \"gmres\" with solver.gmres.matvec = \"fmm\" (no dense matrix)";
    else
      advice = "fewer steps, fewer spanwise panels, or a shorter wake (wake.max_rows, wake.coarsen_after)";
    throw InputError(c.file.string() + ": the case needs " + e.describe() + ", more than the " + format_bytes(limit) + " of " +
                     source + "; use " + advice + ", or raise simulation.max_memory if the estimate is too high");
  }
}

namespace {

/// The surfaces' meshes where they are at t = 0 (in the case axes).
std::vector<Mesh> placed_meshes(const Configuration& cfg) {
  std::vector<Mesh> placed;
  for (size_t i = 0; i < cfg.surfaces.size(); ++i) {
    Mesh m = cfg.surfaces[i].mesh;
    const Pose p = FrameChain{cfg.frames[i]}.pose(0, 1.0);
    m.nodes = (p.R * m.nodes).colwise() + p.origin;
    placed.push_back(std::move(m));
  }
  return placed;
}

/// A mesh crossing itself, a surface on another, and panels inside a closed body (at t = 0).
void check_intersections(const CaseSpec& c, const Configuration& cfg) {
  const std::vector<Surface>& S = cfg.surfaces;
  const std::vector<Mesh> placed = placed_meshes(cfg);
  const std::string at = c.file.string() + ": ";
  double size = 0;  // the configuration's size: the largest surface's bounding-box diagonal
  for (const Mesh& m : placed)
    if (m.num_nodes() > 0) size = std::max(size, (m.nodes.rowwise().maxCoeff() - m.nodes.rowwise().minCoeff()).norm());
  for (size_t i = 0; i < S.size(); ++i)
    if (const auto pq = find_self_intersection(placed[i]))
      throw InputError(at + "surface '" + S[i].name + "' crosses itself: " + panel_name(S[i], pq->first) + " and " +
                       panel_name(S[i], pq->second) + " intersect (a self-intersecting mesh)");
  const double touch = 1e-9 * size;
  for (size_t a = 0; a < S.size(); ++a)
    for (size_t b = 0; b < S.size(); ++b) {
      if (a == b) continue;
      // Every ordered pair: a small plate lying on a large one has its centres on it, not the reverse.
      const auto on = panels_on_mesh(placed[b], placed[a], touch);
      if (!on.empty())
        throw InputError(at + "surface '" + S[b].name + "': the centre of its " + panel_name(S[b], on[0].first) + " lies on " +
                         panel_name(S[a], on[0].second) + " of surface '" + S[a].name +
                         "': coincident or overlapping surfaces (a surface given twice?)");
      if (!S[b].closed) continue;
      const std::vector<int> inside = panels_inside(placed[a], placed[b]);
      if (inside.empty()) continue;
      std::string what = inside.size() == static_cast<size_t>(placed[a].num_panels())
                             ? "surface '" + S[a].name + "' lies inside the closed body '" + S[b].name + "'"
                             : "surface '" + S[a].name + "': " + std::to_string(inside.size()) + " of its " +
                                   std::to_string(placed[a].num_panels()) + " panels lie inside the closed body '" + S[b].name +
                                   "' (the first: " + panel_name(S[a], inside[0]) + ")";
      throw InputError(at + what + "; the flow inside a closed body is not the flow about it: every surface must lie outside "
                                   "the closed bodies (end a wing at the body's surface)");
    }
}

}  // namespace

void check_geometry(const CaseSpec& c, const Configuration& cfg) {
  for (const Surface& s : cfg.surfaces) {
    const Mesh& m = s.mesh;
    for (int i = 0; i < m.num_nodes(); ++i)
      if (!m.nodes.col(i).allFinite())
        throw InputError(c.file.string() + ": surface '" + s.name + "': node " + std::to_string(i + 1) +
                         " has a coordinate that is not a finite number");
    const double size = (m.nodes.rowwise().maxCoeff() - m.nodes.rowwise().minCoeff()).norm();
    const PanelGeometry g = panel_geometry(m.nodes, m.panels);
    for (int p = 0; p < m.num_panels(); ++p)
      if (!(g.areas(p) > 1e-12 * size * size)) {
        char area[64];
        std::snprintf(area, sizeof area, "%.3g", g.areas(p));
        throw InputError(c.file.string() + ": surface '" + s.name + "': " + panel_name(s, p) + " has area " + area +
                         ", not above 1e-12 of the surface's size squared: a degenerate panel (check the chord, span, radius or "
                         "aspect_ratio and the panel counts; a mesh's coincident nodes)");
      }
  }
  check_intersections(c, cfg);
}

}  // namespace fastwake
