#pragma once
// Geometric checks between panels, run on a configuration before any work (fastwake check and
// run): a mesh that crosses itself, one surface lying on another, and panels inside a closed body.
// A quadrilateral panel is taken as its two triangles (a, b, c) and (a, c, d); a panel that repeats
// a node (a triangle, a sphere's pole) as the one triangle it is.
#include <optional>
#include <utility>
#include <vector>

#include "core/geometry.hpp"

namespace fastwake {

/// Two panels of `m` (0-based) that share no node and whose triangles cross, if there are any:
/// an edge of one passes from one side of the other to the other side through it, its end points
/// further than 1e-9 of the triangles' size from that side's plane. Panels that only touch, nearly
/// coplanar ones (a flat surface's nodes are coplanar to rounding) and coplanar overlaps are not
/// reported.
std::optional<std::pair<int, int>> find_self_intersection(const Mesh& m);

/// Generalised winding number of the closed mesh `m` about x: the panels' solid angles seen from x
/// over 4π, ±1 inside (the sign of the orientation), 0 outside.
double winding_number(const Mesh& m, const Vec3& x);

/// The panels of `queries` that lie on a panel of `m`: their centroid within `tolerance` of its
/// plane and inside its outline (by 10⁻⁶ of its size: a centroid on its edge only touches; a
/// convex outline is assumed), their normals parallel (|cos| ≥ 0.999). Pairs (query panel, panel
/// of m), one for each such query panel.
std::vector<std::pair<int, int>> panels_on_mesh(const Mesh& queries, const Mesh& m, double tolerance);

/// The panels of `queries` whose centroid lies inside the closed mesh `body`.
std::vector<int> panels_inside(const Mesh& queries, const Mesh& body);

}  // namespace fastwake
