#include "core/surface.hpp"

#include <stdexcept>
#include <string>

namespace fastwake {

std::string_view to_string(LatticePlacement p) {
  return p == LatticePlacement::QuarterChord ? "quarter-chord" : "mesh";
}

std::optional<LatticePlacement> lattice_placement_from_string(std::string_view s) {
  if (s == "quarter-chord") return LatticePlacement::QuarterChord;
  if (s == "mesh") return LatticePlacement::MeshCoincident;
  return std::nullopt;
}

std::string panel_name(const Surface& s, int p) {
  std::string name = "panel " + std::to_string(p + 1);
  if (s.grid) {
    name += " (chordwise ";
    name += std::to_string(p / s.grid->spanwise + 1);
    name += ", spanwise ";
    name += std::to_string(p % s.grid->spanwise + 1);
    name += ')';
  }
  return name;
}

Lattice build_lattice(const Surface& s, LatticePlacement placement) {
  Lattice L;
  const Mesh& m = s.mesh;
  L.rings = m.panels;
  L.trailing_edge = s.trailing_edge;
  const PanelGeometry pg = panel_geometry(m.nodes, m.panels);
  L.normals = pg.normals;

  if (placement == LatticePlacement::MeshCoincident) {
    L.nodes = m.nodes;
    L.control_points = pg.centroids;
  } else {
    if (!s.grid)
      throw std::invalid_argument("surface '" + s.name +
                                  "': the quarter-chord lattice needs a structured (generated) grid");
    const StructuredGrid g = *s.grid;
    L.nodes.resize(3, m.nodes.cols());
    for (int j = 0; j <= g.spanwise; ++j) {
      for (int i = 0; i < g.chordwise; ++i)
        L.nodes.col(g.node(i, j)) =
            m.nodes.col(g.node(i, j)) + 0.25 * (m.nodes.col(g.node(i + 1, j)) - m.nodes.col(g.node(i, j)));
      const int te = g.node(g.chordwise, j), prev = g.node(g.chordwise - 1, j);
      L.nodes.col(te) = m.nodes.col(te) + 0.25 * (m.nodes.col(te) - m.nodes.col(prev));
    }
    // Control point at the ¾-chord, mid-span point of each mesh panel (bilinear map).
    L.control_points.resize(3, m.panels.cols());
    for (Eigen::Index p = 0; p < m.panels.cols(); ++p) {
      const Vec3 front = 0.5 * (m.nodes.col(m.panels(0, p)) + m.nodes.col(m.panels(3, p)));
      const Vec3 back = 0.5 * (m.nodes.col(m.panels(1, p)) + m.nodes.col(m.panels(2, p)));
      L.control_points.col(p) = 0.25 * front + 0.75 * back;
    }
  }
  L.areas = panel_geometry(L.nodes, L.rings).areas;
  L.topology = build_topology(L.rings, static_cast<int>(L.nodes.cols()));

  // Locate the bound edge under each trailing-edge segment.
  for (size_t k = 0; k + 1 < s.trailing_edge.size(); ++k) {
    const int p = s.trailing_edge_panels[k];
    int found = -1;
    for (int e = 0; e < 4; ++e) {
      if (L.rings(e, p) == s.trailing_edge[k] && L.rings((e + 1) % 4, p) == s.trailing_edge[k + 1])
        found = L.topology.edge_of(e, p);
    }
    if (found < 0)
      throw std::invalid_argument("surface '" + s.name + "': trailing-edge segment " + std::to_string(k) +
                                  " is not an edge of panel " + std::to_string(p) + " in its loop direction");
    L.trailing_edge_edges.push_back(found);
  }
  return L;
}

}  // namespace fastwake
