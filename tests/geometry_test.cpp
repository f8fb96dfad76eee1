// Tests of the mesh layer (core/geometry.hpp) and the vortex-lattice placement (core/surface.hpp):
// topology from connectivity alone, panel areas/centroids/normals against hand-computed values,
// orientation checks on a closed cube, and both lattice placements on a generated flat plate.
#include "core/geometry.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <set>
#include <stdexcept>
#include <tuple>
#include <utility>

#include "core/closed_body.hpp"
#include "core/generators.hpp"
#include "core/intersections.hpp"
#include "core/surface.hpp"

namespace fastwake {
namespace {

constexpr double kDeg = kPi / 180.0;

// An undirected edge as an ordered node pair (by value: std::minmax returns dangling references
// when given temporaries).
std::pair<int, int> undirected(int a, int b) { return {std::min(a, b), std::max(a, b)}; }

// Checks the edge table's own contract: edge e runs a→b in the loop of `plus` (local edge
// plus_local), `minus` walks it b→a, and edge_of points back at e from both sides.
void expect_consistent_edges(const Quads& panels, const Topology& t) {
  for (size_t e = 0; e < t.edges.size(); ++e) {
    const Edge& E = t.edges[e];
    ASSERT_GE(E.plus, 0) << "edge " << e;
    EXPECT_EQ(panels(E.plus_local, E.plus), E.a) << "edge " << e;
    EXPECT_EQ(panels((E.plus_local + 1) % 4, E.plus), E.b) << "edge " << e;
    EXPECT_EQ(t.edge_of(E.plus_local, E.plus), static_cast<int>(e)) << "edge " << e;
    if (E.minus >= 0) {
      EXPECT_EQ(t.edge_of(E.minus_local, E.minus), static_cast<int>(e)) << "edge " << e;
      const int ma = panels(E.minus_local, E.minus), mb = panels((E.minus_local + 1) % 4, E.minus);
      EXPECT_EQ(undirected(ma, mb), undirected(E.a, E.b)) << "edge " << e;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Structured grid: panel (i, j) has nodes (i,j), (i+1,j), (i+1,j+1), (i,j+1) (surface.hpp), so its
// local edge 0 is the j-side (neighbour (i, j−1)), 1 the aft side (i+1, j), 2 the j+1 side
// (i, j+1), 3 the front side (i−1, j).
TEST(Topology, StructuredGridNeighboursMatchIJLayout) {
  FlatPlateParams p;
  p.chordwise_panels = 5;
  p.spanwise_panels = 7;
  p.chordwise_spacing = Spacing::Cosine;
  p.sweep_deg = 20;
  p.dihedral_deg = 5;
  p.alpha_deg = 4;
  const Surface s = make_flat_plate(p, "plate", "wing");
  ASSERT_TRUE(s.grid.has_value());
  const StructuredGrid g = *s.grid;
  const int nc = g.chordwise, ns = g.spanwise;
  const Topology t = build_topology(s.mesh.panels, s.mesh.num_nodes());

  for (int i = 0; i < nc; ++i) {
    for (int j = 0; j < ns; ++j) {
      const int q = g.panel(i, j);
      const std::array<int, 4> expected = {j > 0 ? g.panel(i, j - 1) : -1, i + 1 < nc ? g.panel(i + 1, j) : -1,
                                           j + 1 < ns ? g.panel(i, j + 1) : -1, i > 0 ? g.panel(i - 1, j) : -1};
      for (int k = 0; k < 4; ++k)
        EXPECT_EQ(t.neighbours(k, q), expected[k]) << "panel (" << i << "," << j << ") local edge " << k;
    }
  }
  // Unique edges: nc·(ns+1) chordwise + ns·(nc+1) spanwise; 2(nc+ns) of them on the boundary.
  EXPECT_EQ(t.edges.size(), static_cast<size_t>(nc * (ns + 1) + ns * (nc + 1)));
  const auto free_edges = std::count_if(t.edges.begin(), t.edges.end(), [](const Edge& e) { return e.minus < 0; });
  EXPECT_EQ(free_edges, 2 * (nc + ns));
  EXPECT_TRUE(t.misoriented_edges.empty());
  EXPECT_TRUE(t.nonmanifold_edges.empty());
  expect_consistent_edges(s.mesh.panels, t);
}

// ---------------------------------------------------------------------------------------------
// Triangle A, B, C (repeated last node): area ½|AB × AC|, centroid (A+B+C)/3, normal along
// (C−A)×(C−B). A = (1,0,0), B = (0,2,0), C = (0,0,3): AB × AC = (6,3,2), |…| = 7.
TEST(PanelGeometry, TriangleAreaCentroidNormal) {
  Points nodes(3, 3);
  nodes.col(0) = Vec3(1, 0, 0);
  nodes.col(1) = Vec3(0, 2, 0);
  nodes.col(2) = Vec3(0, 0, 3);
  Quads panels(4, 1);
  panels.col(0) << 0, 1, 2, 2;
  const PanelGeometry g = panel_geometry(nodes, panels);
  EXPECT_NEAR(g.areas(0), 3.5, 1e-14);
  EXPECT_LT((g.centroids.col(0) - Vec3(1.0 / 3, 2.0 / 3, 1.0)).norm(), 1e-14) << g.centroids.col(0).transpose();
  EXPECT_LT((g.normals.col(0) - Vec3(6, 3, 2) / 7.0).norm(), 1e-14) << g.normals.col(0).transpose();
  EXPECT_EQ(panel_corners(panels, 0), 3);
}

// Planar, non-symmetric convex quad, rotated and translated into 3-D: area and area centroid from
// the shoelace formulas in its own plane, A = ½Σ(x_i y_{i+1} − x_{i+1} y_i),
// C = Σ(p_i + p_{i+1})(x_i y_{i+1} − x_{i+1} y_i) / (6A); normal = R ẑ (nodes counter-clockwise).
// The diagonal n1–n3 splits it into triangles of unequal area (2 and 4.25), so a plain average of
// the two triangle centroids (or of the corners) would be caught.
TEST(PanelGeometry, PlanarQuadMatchesShoelace) {
  const std::array<Eigen::Vector2d, 4> q = {Eigen::Vector2d(0, 0), Eigen::Vector2d(4, 0), Eigen::Vector2d(3, 1),
                                            Eigen::Vector2d(0.5, 3)};
  double A = 0;
  Eigen::Vector2d C(0, 0);
  for (int i = 0; i < 4; ++i) {
    const Eigen::Vector2d& p0 = q[i];
    const Eigen::Vector2d& p1 = q[(i + 1) % 4];
    const double cr = p0.x() * p1.y() - p1.x() * p0.y();
    A += 0.5 * cr;
    C += (p0 + p1) * cr;
  }
  C /= 6 * A;
  const Mat3 R = Eigen::AngleAxisd(1.1, Vec3(-1, 2, 0.5).normalized()).toRotationMatrix();
  const Vec3 shift(3, -2, 7);
  Points nodes(3, 4);
  for (int i = 0; i < 4; ++i) nodes.col(i) = shift + R * Vec3(q[i].x(), q[i].y(), 0);
  Quads panels(4, 1);
  panels.col(0) << 0, 1, 2, 3;
  const PanelGeometry g = panel_geometry(nodes, panels);
  EXPECT_NEAR(g.areas(0), A, 1e-13 * A);
  const Vec3 c_expected = shift + R * Vec3(C.x(), C.y(), 0);
  EXPECT_LT((g.centroids.col(0) - c_expected).norm(), 1e-13)
      << g.centroids.col(0).transpose() << " vs " << c_expected.transpose();
  EXPECT_LT((g.normals.col(0) - R * Vec3::UnitZ()).norm(), 1e-14);
  EXPECT_EQ(panel_corners(panels, 0), 4);
}

// Two triangles fanned about node 0 share the edge 0–2, walked in opposite directions. A triangle's
// collapsed local edge 2 (n3 → n4 = n3) has no edge and no neighbour.
TEST(Topology, TrianglesShareEdgesAndSkipCollapsedEdge) {
  Quads panels(4, 2);
  panels.col(0) << 0, 1, 2, 2;
  panels.col(1) << 0, 2, 3, 3;
  const Topology t = build_topology(panels, 4);
  EXPECT_EQ(t.edges.size(), 5u);
  for (int p = 0; p < 2; ++p) {
    EXPECT_EQ(t.edge_of(2, p), -1) << "panel " << p;
    EXPECT_EQ(t.neighbours(2, p), -1) << "panel " << p;
  }
  EXPECT_EQ(t.neighbours(3, 0), 1);  // T0's edge 2→0
  EXPECT_EQ(t.neighbours(0, 1), 0);  // T1's edge 0→2
  EXPECT_EQ(t.neighbours(0, 0), -1);
  EXPECT_EQ(t.neighbours(1, 0), -1);
  EXPECT_EQ(t.neighbours(1, 1), -1);
  EXPECT_EQ(t.neighbours(3, 1), -1);
  EXPECT_EQ(t.edge_of(3, 0), t.edge_of(0, 1));
  EXPECT_TRUE(t.misoriented_edges.empty());
  expect_consistent_edges(panels, t);
}

// ---------------------------------------------------------------------------------------------
// Unit cube [0,1]³, node index x + 2y + 4z, six quads counter-clockwise seen from outside so that
// the normal (n3−n1)×(n4−n2) points out.
struct Cube {
  Points nodes{3, 8};
  Quads panels{4, 6};
  Cube() {
    for (int i = 0; i < 8; ++i) nodes.col(i) = Vec3(i & 1, (i >> 1) & 1, (i >> 2) & 1);
    panels.col(0) << 0, 2, 3, 1;  // z = 0, normal −z
    panels.col(1) << 4, 5, 7, 6;  // z = 1, +z
    panels.col(2) << 0, 1, 5, 4;  // y = 0, −y
    panels.col(3) << 2, 6, 7, 3;  // y = 1, +y
    panels.col(4) << 0, 4, 6, 2;  // x = 0, −x
    panels.col(5) << 1, 3, 7, 5;  // x = 1, +x
  }
};

TEST(Topology, ClosedCubeIsConsistentlyOriented) {
  const Cube cube;
  Mesh mesh{cube.nodes, cube.panels};
  EXPECT_NO_THROW(mesh.validate());
  const Topology t = build_topology(cube.panels, 8);
  EXPECT_EQ(t.edges.size(), 12u);
  for (size_t e = 0; e < t.edges.size(); ++e) {
    EXPECT_GE(t.edges[e].plus, 0) << "edge " << e;
    EXPECT_GE(t.edges[e].minus, 0) << "edge " << e << " is free on a closed surface";
  }
  EXPECT_TRUE(t.misoriented_edges.empty());
  EXPECT_TRUE(t.nonmanifold_edges.empty());
  expect_consistent_edges(cube.panels, t);
  // Each face borders the four faces other than itself and its opposite (faces 2k, 2k+1 opposite).
  for (int p = 0; p < 6; ++p) {
    std::set<int> nb;
    for (int k = 0; k < 4; ++k) nb.insert(t.neighbours(k, p));
    const std::set<int> expected = [&] {
      std::set<int> s;
      for (int q = 0; q < 6; ++q)
        if (q / 2 != p / 2) s.insert(q);
      return s;
    }();
    EXPECT_EQ(nb, expected) << "face " << p;
  }

  const PanelGeometry g = panel_geometry(cube.nodes, cube.panels);
  Vec3 sum = Vec3::Zero();
  const Vec3 centre(0.5, 0.5, 0.5);
  for (int p = 0; p < 6; ++p) {
    EXPECT_NEAR(g.areas(p), 1.0, 1e-15) << "face " << p;
    // Outward: along (centroid − centre), which is a unit-half axis vector for a unit cube.
    EXPECT_LT((g.normals.col(p) - 2.0 * (g.centroids.col(p) - centre)).norm(), 1e-15) << "face " << p;
    sum += g.areas(p) * g.normals.col(p);
  }
  // Closed surface: ∮ n dA = 0.
  EXPECT_LT(sum.norm(), 1e-15) << sum.transpose();
}

// Reversing one face's node order turns its normal inward; its four edges are then walked in the
// same direction by it and by each neighbour, and exactly those four edges are reported.
TEST(Topology, FlippedPanelIsDetected) {
  Cube cube;
  const int flipped = 3;
  const Eigen::Vector4i original = cube.panels.col(flipped);
  cube.panels.col(flipped) << original(0), original(3), original(2), original(1);
  const Topology t = build_topology(cube.panels, 8);
  std::set<std::pair<int, int>> reported;
  for (int e : t.misoriented_edges) reported.insert(undirected(t.edges[e].a, t.edges[e].b));
  std::set<std::pair<int, int>> expected;
  for (int k = 0; k < 4; ++k) expected.insert(undirected(original(k), original((k + 1) % 4)));
  EXPECT_EQ(t.misoriented_edges.size(), 4u);
  EXPECT_EQ(reported, expected);
  EXPECT_TRUE(t.nonmanifold_edges.empty());
  // The links themselves still hold: every cube edge has two panels.
  for (const Edge& e : t.edges) EXPECT_GE(e.minus, 0);
  const PanelGeometry g = panel_geometry(cube.nodes, cube.panels);
  EXPECT_LT((g.normals.col(flipped) - Vec3(0, -1, 0)).norm(), 1e-15) << "flipped +y face now points −y";
}

// Three panels on one edge: the third is reported and left unlinked.
TEST(Topology, NonManifoldEdgeIsReported) {
  Quads panels(4, 3);
  panels.col(0) << 0, 1, 2, 2;
  panels.col(1) << 1, 0, 3, 3;
  panels.col(2) << 1, 0, 4, 4;
  const Topology t = build_topology(panels, 5);
  ASSERT_EQ(t.nonmanifold_edges.size(), 1u);
  const Edge& e = t.edges[t.nonmanifold_edges[0]];
  EXPECT_EQ(undirected(e.a, e.b), std::make_pair(0, 1));
  EXPECT_EQ(e.plus, 0);
  EXPECT_EQ(e.minus, 1);
  EXPECT_EQ(t.neighbours(0, 2), -1);
}

TEST(Mesh, ValidateRejectsBadPanels) {
  Mesh m;
  m.nodes = Points::Zero(3, 4);
  m.nodes.col(1) = Vec3(1, 0, 0);
  m.nodes.col(2) = Vec3(1, 1, 0);
  m.nodes.col(3) = Vec3(0, 1, 0);
  m.panels.resize(4, 1);
  m.panels.col(0) << 0, 1, 2, 3;
  EXPECT_NO_THROW(m.validate());
  m.panels.col(0) << 0, 1, 2, 2;  // triangle: allowed
  EXPECT_NO_THROW(m.validate());
  m.panels.col(0) << 0, 1, 2, 4;  // node out of range
  EXPECT_THROW(m.validate(), std::invalid_argument);
  m.panels.col(0) << 0, 1, 1, 3;  // collapsed edge other than the last
  EXPECT_THROW(m.validate(), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// Flat plate pitched nose-up by α about +y: chord direction (cos α, 0, −sin α), span ŷ, so the
// upper normal is chord × span = (sin α, 0, cos α) — up, tilted backwards.
TEST(FlatPlate, NormalsPointUpAndTiltBackwards) {
  for (double alpha : {0.0, 7.0, -12.0}) {
    FlatPlateParams p;
    p.alpha_deg = alpha;
    p.chord = 1.5;
    p.span = 4.0;
    p.chordwise_panels = 4;
    p.spanwise_panels = 6;
    p.chordwise_spacing = Spacing::Cosine;
    const Surface s = make_flat_plate(p, "plate", "wing");
    const PanelGeometry g = panel_geometry(s.mesh.nodes, s.mesh.panels);
    const Vec3 expected(std::sin(alpha * kDeg), 0, std::cos(alpha * kDeg));
    for (int q = 0; q < s.mesh.num_panels(); ++q)
      EXPECT_LT((g.normals.col(q) - expected).norm(), 1e-14)
          << "alpha=" << alpha << " panel " << q << " n=" << g.normals.col(q).transpose();
    EXPECT_NEAR(g.areas.sum(), p.chord * p.span, 1e-12);
  }
}

// Plate geometry rebuilt here from the generator's documented parametrisation (generators.hpp):
// chord station x, span station y in the plate plane, then pitched nose-up by α about +y:
// P(x, y) = (cos α · x, y, −sin α · x). Cosine chordwise stations x_i = c·½(1 − cos(π i/nc)).
struct PlateReference {
  double chord, span, alpha;
  int nc, ns;
  double x(int i) const { return chord * 0.5 * (1 - std::cos(kPi * i / nc)); }
  double y(double j) const { return span * (j / ns - 0.5); }
  Vec3 P(double xs, double ys) const { return Vec3(std::cos(alpha) * xs, ys, -std::sin(alpha) * xs); }
};

Surface make_reference_plate(const PlateReference& r) {
  FlatPlateParams p;
  p.chord = r.chord;
  p.span = r.span;
  p.alpha_deg = r.alpha / kDeg;
  p.chordwise_panels = r.nc;
  p.spanwise_panels = r.ns;
  p.chordwise_spacing = Spacing::Cosine;
  return make_flat_plate(p, "plate", "wing");
}

// Quarter-chord lattice (Katz & Plotkin): ring node (i, j) sits ¼ of panel i's chord downstream of
// mesh node (i, j); the trailing-edge row is pushed ¼ of the last panel beyond the trailing edge;
// control points at the ¾-chord, mid-span point of each panel. The rings keep the mesh's
// connectivity and normals.
TEST(Lattice, QuarterChordPlacement) {
  const PlateReference r{2.0, 3.0, 5.0 * kDeg, 4, 3};
  const Surface s = make_reference_plate(r);
  const Lattice L = build_lattice(s, LatticePlacement::QuarterChord);
  ASSERT_EQ(L.nodes.cols(), s.mesh.nodes.cols());
  const StructuredGrid g = *s.grid;
  for (int j = 0; j <= r.ns; ++j) {
    for (int i = 0; i <= r.nc; ++i) {
      const double xs = i < r.nc ? r.x(i) + 0.25 * (r.x(i + 1) - r.x(i)) : r.x(r.nc) + 0.25 * (r.x(r.nc) - r.x(r.nc - 1));
      const Vec3 expected = r.P(xs, r.y(j));
      EXPECT_LT((L.nodes.col(g.node(i, j)) - expected).norm(), 1e-14)
          << "ring node (" << i << "," << j << ") " << L.nodes.col(g.node(i, j)).transpose() << " vs "
          << expected.transpose();
    }
  }
  const Vec3 normal(std::sin(r.alpha), 0, std::cos(r.alpha));
  double area_sum = 0;
  for (int i = 0; i < r.nc; ++i) {
    for (int j = 0; j < r.ns; ++j) {
      const int q = g.panel(i, j);
      const Vec3 cp = r.P(r.x(i) + 0.75 * (r.x(i + 1) - r.x(i)), r.y(j + 0.5));
      EXPECT_LT((L.control_points.col(q) - cp).norm(), 1e-14) << "control point (" << i << "," << j << ")";
      EXPECT_LT((L.normals.col(q) - normal).norm(), 1e-14);
      // Ring chord: from panel i's quarter point to panel i+1's (or ¼ of the last panel past the TE).
      const double back = i + 1 < r.nc ? r.x(i + 1) + 0.25 * (r.x(i + 2) - r.x(i + 1))
                                       : r.x(r.nc) + 0.25 * (r.x(r.nc) - r.x(r.nc - 1));
      const double front = r.x(i) + 0.25 * (r.x(i + 1) - r.x(i));
      EXPECT_NEAR(L.areas(q), (back - front) * r.span / r.ns, 1e-13) << "ring (" << i << "," << j << ")";
      area_sum += L.areas(q);
    }
  }
  // Cosine spacing is symmetric (first and last panels equal), so the shifted rings cover c·b.
  EXPECT_NEAR(area_sum, r.chord * r.span, 1e-12);
  EXPECT_EQ(L.rings, s.mesh.panels);
  EXPECT_TRUE(L.topology.misoriented_edges.empty());
  // The trailing-edge bound edges are the shifted TE row's ring edges, in shedding order.
  ASSERT_EQ(L.trailing_edge_edges.size(), static_cast<size_t>(r.ns));
  for (int k = 0; k < r.ns; ++k) {
    const Edge& e = L.topology.edges[L.trailing_edge_edges[k]];
    EXPECT_EQ(e.a, s.trailing_edge[k]);
    EXPECT_EQ(e.b, s.trailing_edge[k + 1]);
    EXPECT_EQ(e.minus, -1) << "a trailing-edge ring edge is free";
  }
}

// Mesh-coincident lattice (thesis, Mook et al.): rings on the mesh nodes, control points at the
// panel centroids — for these planar rectangles the centre P((x_i + x_{i+1})/2, y_{j+½}).
TEST(Lattice, MeshCoincidentPlacementUsesCentroids) {
  const PlateReference r{2.0, 3.0, -3.0 * kDeg, 4, 3};
  const Surface s = make_reference_plate(r);
  const Lattice L = build_lattice(s, LatticePlacement::MeshCoincident);
  EXPECT_EQ(L.nodes, s.mesh.nodes);
  const PanelGeometry pg = panel_geometry(s.mesh.nodes, s.mesh.panels);
  const StructuredGrid g = *s.grid;
  for (int i = 0; i < r.nc; ++i) {
    for (int j = 0; j < r.ns; ++j) {
      const int q = g.panel(i, j);
      const Vec3 centre = r.P(0.5 * (r.x(i) + r.x(i + 1)), r.y(j + 0.5));
      EXPECT_LT((L.control_points.col(q) - centre).norm(), 1e-14) << "panel (" << i << "," << j << ")";
      EXPECT_LT((L.control_points.col(q) - pg.centroids.col(q)).norm(), 1e-15);
      EXPECT_NEAR(L.areas(q), (r.x(i + 1) - r.x(i)) * r.span / r.ns, 1e-13);
    }
  }
  EXPECT_NEAR(L.areas.sum(), r.chord * r.span, 1e-12);
}

TEST(Lattice, QuarterChordNeedsAStructuredGrid) {
  Surface s = make_reference_plate(PlateReference{1.0, 2.0, 0.0, 2, 2});
  s.grid.reset();
  EXPECT_THROW(build_lattice(s, LatticePlacement::QuarterChord), std::invalid_argument);
  EXPECT_NO_THROW(build_lattice(s, LatticePlacement::MeshCoincident));
}

TEST(Lattice, PlacementNamesRoundTrip) {
  for (LatticePlacement p : {LatticePlacement::QuarterChord, LatticePlacement::MeshCoincident})
    EXPECT_EQ(lattice_placement_from_string(to_string(p)), p);
  EXPECT_FALSE(lattice_placement_from_string("quarter").has_value());
}

// The unit cube [0, 1]^3 as a closed mesh with outward normals.
Mesh unit_cube() {
  Mesh m;
  m.nodes.resize(3, 8);
  for (int v = 0; v < 8; ++v) m.nodes.col(v) = Vec3(v >> 2, (v >> 1) & 1, v & 1);
  m.panels.resize(4, 6);
  m.panels << 0, 4, 0, 2, 0, 1,  //
      1, 6, 4, 3, 2, 5,          //
      3, 7, 5, 7, 6, 7,          //
      2, 5, 1, 6, 4, 3;
  return m;
}

// The winding number is 1 inside a closed, outward mesh and 0 outside (near and far), also for
// a curved body of many panels; it is what `check` uses to find panels inside a closed body.
TEST(Intersections, WindingNumberIsOneInsideAndZeroOutside) {
  const Mesh cube = unit_cube();
  EXPECT_GT(check_closed_mesh(cube).volume, 0) << "the test cube must be outward";
  EXPECT_NEAR(winding_number(cube, Vec3(0.5, 0.5, 0.5)), 1.0, 1e-12);
  EXPECT_NEAR(winding_number(cube, Vec3(0.99, 0.01, 0.5)), 1.0, 1e-12);
  EXPECT_NEAR(winding_number(cube, Vec3(1.01, 0.5, 0.5)), 0.0, 1e-12);
  EXPECT_NEAR(winding_number(cube, Vec3(-40, 7, 3)), 0.0, 1e-12);
  const Surface ball = make_sphere(SphereParams{}, "ball", "ball");
  EXPECT_NEAR(winding_number(ball.mesh, Vec3(0.3, -0.2, 0.9)), 1.0, 1e-9);
  EXPECT_NEAR(winding_number(ball.mesh, Vec3(0.3, -0.2, 1.01)), 0.0, 1e-9);
  // A plate of span 4 (y in [0, 4], 8 uniform strips) and chord 0.5 through the cube at z = 0.5:
  // its 2 strips of centres y < 1, 8 of its 32 panels, are inside.
  FlatPlateParams pp;
  pp.span = 4;
  pp.chord = 0.5;
  pp.origin = Vec3(0.2, 2, 0.5);
  const Mesh plate = make_flat_plate(pp, "p", "p").mesh;
  const std::vector<int> in = panels_inside(plate, cube);
  EXPECT_EQ(in.size(), 8u);
  for (int p : in) EXPECT_LT(panel_geometry(plate.nodes, plate.panels).centroids(1, p), 1.0);
}

// Generated bodies do not cross themselves (no false alarms on curved meshes with triangle
// fans at their poles); a cube with one corner pushed through the opposite face does.
TEST(Intersections, SelfIntersectionIsFoundAndGeneratedBodiesAreClean) {
  EXPECT_FALSE(find_self_intersection(unit_cube()).has_value());
  EXPECT_FALSE(find_self_intersection(make_sphere(SphereParams{}, "s", "s").mesh).has_value());
  SphereParams cube_sphere;
  cube_sphere.mesh = SphereMesh::CubeSphere;
  EXPECT_FALSE(find_self_intersection(make_sphere(cube_sphere, "s", "s").mesh).has_value());
  EXPECT_FALSE(find_self_intersection(make_fuselage(FuselageParams{}, "f", "f").mesh).has_value());
  Mesh dented = unit_cube();
  dented.nodes.col(7) = Vec3(0.4, 0.6, -0.5);  // corner (1, 1, 1) through the face z = 0
  const auto hit = find_self_intersection(dented);
  ASSERT_TRUE(hit.has_value());
  EXPECT_NE(hit->first, hit->second);
  // Two coincident plates: every centre of one lies on the other; 10^-6 apart, none at 10^-9.
  const Mesh a = make_flat_plate(FlatPlateParams{}, "a", "a").mesh;
  Mesh b = a;
  EXPECT_EQ(panels_on_mesh(b, a, 1e-9).size(), static_cast<size_t>(a.num_panels()));
  b.nodes.row(2).array() += 1e-6;
  EXPECT_TRUE(panels_on_mesh(b, a, 1e-9).empty());
}

// Flat surfaces tilted out of the case axes have nodes coplanar only to rounding: swept, tapered
// and twisted plates at incidence must not cross themselves (they did, to rounding, before the
// plane test had a tolerance), and neither must a rotor's blades.
TEST(Intersections, TiltedSweptAndTaperedPlatesDoNotCrossThemselves) {
  for (const auto& [sweep, taper, chordwise] : {std::tuple{30.0, 1.0, 4}, std::tuple{0.0, 0.3, 8}, std::tuple{45.0, 0.5, 8}}) {
    FlatPlateParams p;
    p.span = 8;
    p.alpha_deg = 5;
    p.sweep_deg = sweep;
    p.taper_ratio = taper;
    p.chordwise_panels = chordwise;
    p.spanwise_panels = 20;
    EXPECT_FALSE(find_self_intersection(make_flat_plate(p, "w", "w").mesh).has_value()) << sweep << " " << taper;
  }
}

// Lying on another surface means inside its panel: an end plate whose middle panel's centre is
// on a wing's tip edge only touches the wing; a small plate on a large one is on it (and the
// large one is not on the small one: `check` tests both ways).
TEST(Intersections, OnAnotherSurfaceMeansInsideOneOfItsPanels) {
  FlatPlateParams wing;
  wing.span = 4;
  const Mesh w = make_flat_plate(wing, "w", "w").mesh;  // y in [-2, 2], z = 0
  Mesh plate;  // a vertical end plate at y = 2: 3 panels from z = -0.3 to 0.3, the middle one centred on z = 0
  plate.nodes.resize(3, 8);
  plate.panels.resize(4, 3);
  for (int k = 0; k < 4; ++k) {
    plate.nodes.col(2 * k) = Vec3(0, 2, -0.3 + 0.2 * k);
    plate.nodes.col(2 * k + 1) = Vec3(1, 2, -0.3 + 0.2 * k);
  }
  for (int k = 0; k < 3; ++k) plate.panels.col(k) << 2 * k, 2 * k + 1, 2 * k + 3, 2 * k + 2;
  EXPECT_TRUE(panels_on_mesh(plate, w, 1e-9).empty());
  FlatPlateParams small;
  small.span = 0.3;
  small.chord = 0.3;
  small.origin = Vec3(0.2, 0.4, 0);
  small.chordwise_panels = 1;
  small.spanwise_panels = 1;
  const Mesh sm = make_flat_plate(small, "s", "s").mesh;
  EXPECT_EQ(panels_on_mesh(sm, w, 1e-9).size(), 1u);
  EXPECT_TRUE(panels_on_mesh(w, sm, 1e-9).empty());
}

}  // namespace
}  // namespace fastwake
