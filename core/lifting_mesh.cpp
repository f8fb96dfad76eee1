#include "core/lifting_mesh.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <utility>

namespace fastwake {

namespace {

using EdgeKey = std::pair<int, int>;
EdgeKey key(int a, int b) { return {std::min(a, b), std::max(a, b)}; }

/// "node 7 at (0.25, 1, 0)": numbered from 1, as the mesh's nodes after merging.
std::string node_name(const Mesh& m, int n) {
  std::ostringstream os;
  os << "node " << n + 1 << " at (" << m.nodes(0, n) << ", " << m.nodes(1, n) << ", " << m.nodes(2, n) << ")";
  return os.str();
}

[[noreturn]] void fail(const std::string& what) {
  throw std::invalid_argument("a lifting mesh must be one structured patch of quadrilaterals: " + what);
}

}  // namespace

Surface make_lifting_mesh(const Mesh& mesh, const TrailingEdgeMark& mark, std::string name, std::string group) {
  const int P = mesh.num_panels(), N = mesh.num_nodes();
  if (P == 0) fail("the mesh has no panels");
  std::map<EdgeKey, std::vector<int>> faces_of;
  for (int p = 0; p < P; ++p)
    for (int k = 0; k < 4; ++k)
      if (mesh.panels(k, p) != mesh.panels((k + 1) % 4, p)) faces_of[key(mesh.panels(k, p), mesh.panels((k + 1) % 4, p))].push_back(p);
  if (std::none_of(faces_of.begin(), faces_of.end(), [](const auto& e) { return e.second.size() == 1; }))
    throw std::invalid_argument("the mesh is closed (no edge belongs to one panel only): closed = false needs an open patch; "
                                "leave out closed for a closed body");
  for (int p = 0; p < P; ++p)
    if (panel_corners(mesh.panels, p) != 4) fail("panel " + std::to_string(p + 1) + " is a triangle");
  // The boundary: edges of one panel, each boundary node on exactly two of them.
  std::vector<std::vector<int>> boundary(static_cast<size_t>(N));
  for (const auto& [e, f] : faces_of) {
    if (f.size() > 2)
      fail("the edge from " + node_name(mesh, e.first) + " to " + node_name(mesh, e.second) + " belongs to " +
           std::to_string(f.size()) + " panels");
    if (f.size() == 1) {
      boundary[static_cast<size_t>(e.first)].push_back(e.second);
      boundary[static_cast<size_t>(e.second)].push_back(e.first);
    }
  }
  std::vector<int> valence(static_cast<size_t>(N), 0);
  for (int p = 0; p < P; ++p)
    for (int k = 0; k < 4; ++k) ++valence[static_cast<size_t>(mesh.panels(k, p))];
  int boundary_nodes = 0, first_corner = -1, corners = 0;
  for (int n = 0; n < N; ++n) {
    const size_t b = boundary[static_cast<size_t>(n)].size();
    if (b == 0) continue;
    if (b != 2) fail("the boundary passes " + std::to_string(b / 2) + " times through " + node_name(mesh, n));
    ++boundary_nodes;
    if (valence[static_cast<size_t>(n)] == 1) {
      ++corners;
      if (first_corner < 0) first_corner = n;
    }
  }
  if (corners != 4)
    fail("it has " + std::to_string(corners) + " corners (boundary nodes of one panel only), not 4");
  // Walk the boundary from a corner and cut it into its four sides, corner to corner.
  std::vector<int> cycle;
  for (int prev = -1, cur = first_corner;;) {
    cycle.push_back(cur);
    const auto& nb = boundary[static_cast<size_t>(cur)];
    const int next = nb[0] != prev ? nb[0] : nb[1];
    prev = cur;
    cur = next;
    if (cur == first_corner) break;
  }
  if (static_cast<int>(cycle.size()) != boundary_nodes) fail("its boundary is more than one loop (the patch has a hole)");
  std::vector<std::vector<int>> sides;
  for (size_t k = 0; k < cycle.size(); ++k) {
    const int n = cycle[k];
    if (valence[static_cast<size_t>(n)] == 1) sides.emplace_back();
    sides.back().push_back(n);
    if (k + 1 < cycle.size() && valence[static_cast<size_t>(cycle[k + 1])] == 1) sides.back().push_back(cycle[k + 1]);
  }
  sides.back().push_back(first_corner);
  if (sides[0].size() != sides[2].size() || sides[1].size() != sides[3].size())
    fail("its opposite sides have different numbers of nodes (" + std::to_string(sides[0].size()) + " and " +
         std::to_string(sides[2].size()) + ", " + std::to_string(sides[1].size()) + " and " + std::to_string(sides[3].size()) + ")");

  // The trailing edge: the side its marks cover, or the side furthest along the direction.
  int te = -1;
  if (!mark.edges.empty()) {
    std::set<EdgeKey> marked;
    for (const auto& e : mark.edges) marked.insert(key(e[0], e[1]));
    for (int s = 0; s < 4 && te < 0; ++s) {
      size_t hits = 0;
      for (size_t k = 0; k + 1 < sides[static_cast<size_t>(s)].size(); ++k)
        hits += marked.count(key(sides[static_cast<size_t>(s)][k], sides[static_cast<size_t>(s)][k + 1]));
      if (hits + 1 == sides[static_cast<size_t>(s)].size() && hits == marked.size()) te = s;
    }
    if (te < 0)
      throw std::invalid_argument("the line elements marking the trailing edge (" + std::to_string(marked.size()) +
                                  " segments) are not exactly one whole side of the patch (its sides have " +
                                  std::to_string(sides[0].size() - 1) + " and " + std::to_string(sides[1].size() - 1) +
                                  " edges)");
  } else {
    if (mark.direction.isZero(0))
      throw std::invalid_argument("no line elements mark the trailing edge of this lifting mesh (OBJ 'l' records, Gmsh 2-node "
                                  "lines); add them, or give trailing_edge = \"+x\" (or another axis) for the side furthest that way");
    std::array<double, 4> reach{};
    for (size_t s = 0; s < 4; ++s) {
      for (int n : sides[s]) reach[s] += mark.direction.dot(mesh.nodes.col(n));
      reach[s] /= static_cast<double>(sides[s].size());
    }
    const double size = (mesh.nodes.rowwise().maxCoeff() - mesh.nodes.rowwise().minCoeff()).norm();
    te = static_cast<int>(std::max_element(reach.begin(), reach.end()) - reach.begin());
    for (int s = 0; s < 4; ++s)
      if (s != te && reach[static_cast<size_t>(s)] > reach[static_cast<size_t>(te)] - 1e-9 * size)
        throw std::invalid_argument("two sides of the patch are equally far along the trailing-edge direction; mark the "
                                    "trailing edge with line elements or give another direction");
  }
  auto side = [&](int s) -> const std::vector<int>& { return sides[static_cast<size_t>((s % 4 + 4) % 4)]; };
  const int ns = static_cast<int>(side(te).size()) - 1, nc = static_cast<int>(side(te + 1).size()) - 1;
  // March from the leading edge (the opposite side, walked so that its first node joins the
  // trailing edge's first node along side te + 3) panel row by panel row to the trailing edge.
  std::vector<std::vector<int>> rows{std::vector<int>(side(te + 2).rbegin(), side(te + 2).rend())};
  std::vector<int> row_faces(static_cast<size_t>(ns), -1), used(static_cast<size_t>(P), 0);
  std::vector<int> grid_panels;
  for (int i = 0; i < nc; ++i) {
    const std::vector<int>& row = rows.back();
    std::vector<int> next(static_cast<size_t>(ns + 1), -1);
    for (int j = 0; j < ns; ++j) {
      const int a = row[static_cast<size_t>(j)], b = row[static_cast<size_t>(j + 1)];
      int face = -1;
      for (int f : faces_of[key(a, b)])
        if (f != row_faces[static_cast<size_t>(j)]) face = f;
      if (face < 0 || used[static_cast<size_t>(face)]++)
        fail("no panel continues the chordwise row " + std::to_string(i + 1) + " beyond the edge from " + node_name(mesh, a) +
             " to " + node_name(mesh, b));
      row_faces[static_cast<size_t>(j)] = face;
      grid_panels.push_back(face);
      const Eigen::Vector4i q = mesh.panels.col(face);
      const int ka = static_cast<int>(std::find(q.data(), q.data() + 4, a) - q.data());
      const bool forward = q((ka + 1) % 4) == b;  // a → b in the panel's own loop
      const int after_a = forward ? q((ka + 3) % 4) : q((ka + 1) % 4);
      const int after_b = forward ? q((ka + 2) % 4) : q((ka + 2) % 4);
      for (auto [slot, n] : {std::pair{j, after_a}, std::pair{j + 1, after_b}}) {
        int& s = next[static_cast<size_t>(slot)];
        if (s >= 0 && s != n) fail("the chordwise lines do not meet at " + node_name(mesh, n));
        s = n;
      }
    }
    rows.push_back(std::move(next));
  }
  if (rows.back() != side(te) || static_cast<int>(grid_panels.size()) != P || (nc + 1) * (ns + 1) != N)
    fail("its panels do not fill an " + std::to_string(nc) + " x " + std::to_string(ns) + " grid between the leading and trailing edges");

  // Keep the mesh's own orientation: reverse the span direction if the grid's loop runs the other way.
  const StructuredGrid g{nc, ns};
  auto orientation = [&](int i, int j) {
    const Eigen::Vector4i q = mesh.panels.col(grid_panels[static_cast<size_t>(i * ns + j)]);
    const int n = rows[static_cast<size_t>(i)][static_cast<size_t>(j)];
    const int k = static_cast<int>(std::find(q.data(), q.data() + 4, n) - q.data());
    return q((k + 1) % 4) == rows[static_cast<size_t>(i + 1)][static_cast<size_t>(j)] ? 1 : -1;
  };
  const int sense = orientation(0, 0);
  for (int i = 0; i < nc; ++i)
    for (int j = 0; j < ns; ++j)
      if (orientation(i, j) != sense)
        fail("its panels are not consistently oriented (panel " + std::to_string(grid_panels[static_cast<size_t>(i * ns + j)] + 1) +
             " runs the other way round)");
  if (sense < 0)
    for (auto& r : rows) std::reverse(r.begin(), r.end());

  Surface s;
  s.name = std::move(name);
  s.group = std::move(group);
  s.grid = g;
  s.mesh.nodes.resize(3, N);
  for (int i = 0; i <= nc; ++i)
    for (int j = 0; j <= ns; ++j) s.mesh.nodes.col(g.node(i, j)) = mesh.nodes.col(rows[static_cast<size_t>(i)][static_cast<size_t>(j)]);
  s.mesh.panels.resize(4, P);
  for (int i = 0; i < nc; ++i)
    for (int j = 0; j < ns; ++j) s.mesh.panels.col(g.panel(i, j)) << g.node(i, j), g.node(i + 1, j), g.node(i + 1, j + 1), g.node(i, j + 1);
  double chord = 0;
  for (int j = 0; j <= ns; ++j) {
    s.trailing_edge.push_back(g.node(nc, j));
    chord += (s.mesh.nodes.col(g.node(nc, j)) - s.mesh.nodes.col(g.node(0, j))).norm();
  }
  for (int j = 0; j < ns; ++j) s.trailing_edge_panels.push_back(g.panel(nc - 1, j));
  s.chord = chord / (ns + 1);
  return s;
}

}  // namespace fastwake
