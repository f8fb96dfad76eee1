#pragma once
// Lifting surfaces and their vortex-ring lattices.
//
// A Surface is primary data: a mesh, the trailing edge that sheds its wake, and (for generated
// structured grids) the chordwise × spanwise layout. A Lattice is derived from a Surface and a
// placement rule: ring corner nodes, control points, normals, areas and the unique ring edges.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <memory>

#include "core/geometry.hpp"
#include "core/polar.hpp"

namespace fastwake {

/// Structured layout of a generated surface: node (i, j) = i·(ns+1) + j, panel (i, j) = i·ns + j,
/// i = 0…nc chordwise from the leading edge, j = 0…ns spanwise. Panel (i, j) has nodes
/// (i,j), (i+1,j), (i+1,j+1), (i,j+1); the trailing edge is the node row i = nc.
struct StructuredGrid {
  int chordwise = 0;  ///< nc: panels along the chord
  int spanwise = 0;   ///< ns: panels along the span
  int node(int i, int j) const { return i * (spanwise + 1) + j; }
  int panel(int i, int j) const { return i * spanwise + j; }
};

struct Surface {
  std::string name;
  std::string group;
  Mesh mesh;
  bool lifting = true;
  /// A closed (bluff) body: no wake, outward normals, ring circulations unique up to a constant.
  bool closed = false;
  std::optional<StructuredGrid> grid;
  /// Trailing-edge nodes in shedding order: segment k runs trailing_edge[k] → trailing_edge[k+1]
  /// in the loop direction of its bound panel trailing_edge_panels[k].
  std::vector<int> trailing_edge;
  std::vector<int> trailing_edge_panels;
  /// Which end of the trailing edge is a blade root (for wakes without a root vortex):
  /// 0 = trailing_edge.front(), 1 = trailing_edge.back(), −1 = none (wings).
  int root_end = -1;
  /// Reference chord of the surface (used for default wake lengths and spanwise loads).
  double chord = 1.0;
  /// The airfoil section (structured lifting surfaces): profile drag from its polar, and with
  /// viscous_correction the lattice matched to it strip by strip (core/sections.hpp).
  std::shared_ptr<const Polar> polar;
  bool viscous_correction = false;
  /// The thin-airfoil zero-lift angle of the sections' mean line (rad; 0 for flat sections).
  double zero_lift_angle = 0.0;
  /// The fluid's kinematic viscosity, for the strips' Reynolds numbers V c / ν on a polar with
  /// Reynolds-number tables (0: not given; such polars then need it, read_case checks).
  double kinematic_viscosity = 0.0;
  /// The Reynolds number of a section of chord c at speed V (0 without a viscosity).
  double reynolds(double V, double c) const { return kinematic_viscosity > 0 ? V * c / kinematic_viscosity : 0.0; }
};

/// Where the vortex rings sit relative to the mesh (docs/theory.md, "Vortex lattice").
enum class LatticePlacement {
  QuarterChord,   ///< rings shifted ¼ panel downstream, control points at the ¾-panel point (Katz & Plotkin)
  MeshCoincident  ///< rings on the mesh edges, control points at panel centroids (thesis, Mook et al.)
};

std::string_view to_string(LatticePlacement p);
std::optional<LatticePlacement> lattice_placement_from_string(std::string_view s);

struct Lattice {
  Points nodes;            ///< 3×N ring corners, numbered as the mesh nodes
  Quads rings;             ///< 4×P, the mesh panels' connectivity
  Topology topology;       ///< unique ring edges and neighbours
  Points control_points;   ///< 3×P
  Points normals;          ///< 3×P unit normals (of the mesh panels)
  Eigen::VectorXd areas;   ///< ring areas
  std::vector<int> trailing_edge;  ///< ring-node indices of the trailing edge (see Surface)
  /// For trailing-edge segment k, the index into topology.edges of the bound ring edge there.
  std::vector<int> trailing_edge_edges;
  int num_rings() const { return static_cast<int>(rings.cols()); }
};

/// "panel p (chordwise i, spanwise j)" (1-based) for panel index p (0-based) of s; without a
/// structured grid, "panel p".
std::string panel_name(const Surface& s, int p);

/// Builds the lattice. QuarterChord needs a structured grid; throws std::invalid_argument otherwise.
Lattice build_lattice(const Surface& s, LatticePlacement placement);

}  // namespace fastwake
