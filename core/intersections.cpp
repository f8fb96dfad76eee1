#include "core/intersections.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numbers>

#include "core/point_search.hpp"

namespace fastwake {
namespace {

struct Triangle {
  std::array<int, 3> v;
  int panel;
};

// Each panel's distinct corners as one or two triangles (fewer than 3 corners: none).
std::vector<Triangle> triangles(const Mesh& m) {
  std::vector<Triangle> t;
  t.reserve(2 * static_cast<size_t>(m.num_panels()));
  for (int p = 0; p < m.num_panels(); ++p) {
    std::array<int, 4> c{};
    int n = 0;
    for (int k = 0; k < 4; ++k) {
      const int v = m.panels(k, p);
      if (std::find(c.begin(), c.begin() + n, v) == c.begin() + n) c[static_cast<size_t>(n++)] = v;
    }
    if (n >= 3) t.push_back({{c[0], c[1], c[2]}, p});
    if (n == 4) t.push_back({{c[0], c[2], c[3]}, p});
  }
  return t;
}

// Barycentric coordinates of x (in the plane of abc, or its projection there) in triangle abc.
Vec3 barycentric(const Vec3& x, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 e0 = b - a, e1 = c - a, d = x - a;
  const double d00 = e0.dot(e0), d01 = e0.dot(e1), d11 = e1.dot(e1), d20 = d.dot(e0), d21 = d.dot(e1);
  const double den = d00 * d11 - d01 * d01;
  const double v = (d11 * d20 - d01 * d21) / den, w = (d00 * d21 - d01 * d20) / den;
  return Vec3(1 - v - w, v, w);
}

// The segment pq passes from one side of triangle abc's plane to the other, both end points
// further from it than 1e-9 of the longer of the segment and the triangle's longest edge (nodes
// of a flat, tilted surface are coplanar only to rounding: that is touching), and the crossing
// point lies in the closed triangle (its edges included: a crossing exactly on the diagonal of a
// quadrilateral panel counts).
bool segment_crosses(const Vec3& p, const Vec3& q, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 n = (b - a).cross(c - a);
  const double nn = n.norm();
  if (!(nn > 0)) return false;
  const double size = std::max({(q - p).norm(), (b - a).norm(), (c - b).norm(), (a - c).norm()});
  const double sp = n.dot(p - a) / nn, sq = n.dot(q - a) / nn, touch = 1e-9 * size;  // signed distances
  if (!((sp > touch && sq < -touch) || (sp < -touch && sq > touch))) return false;
  const Vec3 x = p + sp / (sp - sq) * (q - p);
  return (barycentric(x, a, b, c).array() >= -1e-9).all();
}

bool triangles_cross(const Points& x, const Triangle& s, const Triangle& t) {
  for (int k = 0; k < 3; ++k) {
    const Vec3 p = x.col(s.v[static_cast<size_t>(k)]), q = x.col(s.v[static_cast<size_t>((k + 1) % 3)]);
    if (segment_crosses(p, q, x.col(t.v[0]), x.col(t.v[1]), x.col(t.v[2]))) return true;
    const Vec3 r = x.col(t.v[static_cast<size_t>(k)]), u = x.col(t.v[static_cast<size_t>((k + 1) % 3)]);
    if (segment_crosses(r, u, x.col(s.v[0]), x.col(s.v[1]), x.col(s.v[2]))) return true;
  }
  return false;
}

bool share_node(const Mesh& m, int p, int q) {
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      if (m.panels(i, p) == m.panels(j, q)) return true;
  return false;
}

}  // namespace

std::optional<std::pair<int, int>> find_self_intersection(const Mesh& m) {
  const std::vector<Triangle> tri = triangles(m);
  if (tri.size() < 2) return std::nullopt;
  const Points& x = m.nodes;
  // Sweep along the mesh's longest extent: triangles sorted by their lowest coordinate there.
  Eigen::Index axis = 0;
  (x.rowwise().maxCoeff() - x.rowwise().minCoeff()).maxCoeff(&axis);
  std::vector<Eigen::Vector3d> lo(tri.size()), hi(tri.size());
  for (size_t i = 0; i < tri.size(); ++i) {
    lo[i] = x.col(tri[i].v[0]).cwiseMin(x.col(tri[i].v[1])).cwiseMin(x.col(tri[i].v[2]));
    hi[i] = x.col(tri[i].v[0]).cwiseMax(x.col(tri[i].v[1])).cwiseMax(x.col(tri[i].v[2]));
  }
  std::vector<size_t> order(tri.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return lo[a](axis) < lo[b](axis) || (lo[a](axis) == lo[b](axis) && a < b); });
  for (size_t i = 0; i < order.size(); ++i) {
    const size_t a = order[i];
    for (size_t j = i + 1; j < order.size() && lo[order[j]](axis) <= hi[a](axis); ++j) {
      const size_t b = order[j];
      if (tri[a].panel == tri[b].panel) continue;
      if ((lo[b].array() > hi[a].array()).any() || (lo[a].array() > hi[b].array()).any()) continue;
      if (share_node(m, tri[a].panel, tri[b].panel)) continue;
      if (triangles_cross(x, tri[a], tri[b]))
        return std::make_pair(std::min(tri[a].panel, tri[b].panel), std::max(tri[a].panel, tri[b].panel));
    }
  }
  return std::nullopt;
}

namespace {
double winding_number(const std::vector<Triangle>& tri, const Points& nodes, const Vec3& x) {
  double omega = 0;
  for (const Triangle& t : tri) {
    const Vec3 a = nodes.col(t.v[0]) - x, b = nodes.col(t.v[1]) - x, c = nodes.col(t.v[2]) - x;
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    // The solid angle of a triangle seen from the origin (Van Oosterom and Strackee, 1983).
    omega += 2 * std::atan2(a.dot(b.cross(c)), la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la);
  }
  return omega / (4 * std::numbers::pi);
}
}  // namespace

double winding_number(const Mesh& m, const Vec3& x) { return winding_number(triangles(m), m.nodes, x); }

std::vector<std::pair<int, int>> panels_on_mesh(const Mesh& queries, const Mesh& m, double tolerance) {
  std::vector<std::pair<int, int>> found;
  if (queries.num_panels() == 0 || m.num_panels() == 0) return found;
  const PanelGeometry mg = panel_geometry(m.nodes, m.panels), qg = panel_geometry(queries.nodes, queries.panels);
  // The panels of m in classes of their reach (the largest distance from their centroid to a
  // corner, within a factor of 2), each class searched with its own radius: one large panel does
  // not make every query look at every panel.
  std::map<int, std::vector<int>> classes;
  std::vector<double> reach(static_cast<size_t>(m.num_panels()), 0.0);
  for (int p = 0; p < m.num_panels(); ++p) {
    for (int k = 0; k < 4; ++k) reach[static_cast<size_t>(p)] = std::max(reach[static_cast<size_t>(p)], (m.nodes.col(m.panels(k, p)) - mg.centroids.col(p)).norm());
    classes[std::ilogb(std::max(reach[static_cast<size_t>(p)], 1e-300))].push_back(p);
  }
  // x on panel p: near its plane, parallel to it, and inside its outline by 10^-6 of its size (a
  // panel whose centre is on another surface's edge, as an end plate's on a wing tip, touches it).
  auto on_panel = [&](const Vec3& x, const Vec3& nq, int p) {
    const Vec3 n = mg.normals.col(p);
    if (!(std::abs(n.dot(x - Vec3(mg.centroids.col(p)))) <= tolerance) || !(std::abs(n.dot(nq)) >= 0.999)) return false;
    const double margin = 1e-6 * reach[static_cast<size_t>(p)];
    for (int k = 0; k < 4; ++k) {
      const Vec3 a = m.nodes.col(m.panels(k, p)), b = m.nodes.col(m.panels((k + 1) % 4, p));
      const double len = (b - a).norm();
      if (len == 0) continue;  // a triangle's repeated node
      if (!((b - a).cross(x - a).dot(n) / len >= margin)) return false;
    }
    return true;
  };
  std::vector<int> first(static_cast<size_t>(queries.num_panels()), -1);
  for (const auto& [level, members] : classes) {
    Points centres(3, static_cast<Eigen::Index>(members.size()));
    double radius = 0;
    for (size_t j = 0; j < members.size(); ++j) {
      centres.col(static_cast<Eigen::Index>(j)) = mg.centroids.col(members[j]);
      radius = std::max(radius, reach[static_cast<size_t>(members[j])]);
    }
    const NeighbourLists near = radius_neighbours(centres, qg.centroids, radius + tolerance);
    for (int i = 0; i < queries.num_panels(); ++i) {
      if (first[static_cast<size_t>(i)] >= 0) continue;
      for (int k = near.offset[static_cast<size_t>(i)]; k < near.offset[static_cast<size_t>(i) + 1]; ++k) {
        const int p = members[static_cast<size_t>(near.index[static_cast<size_t>(k)])];
        if (on_panel(qg.centroids.col(i), qg.normals.col(i), p)) {
          first[static_cast<size_t>(i)] = p;
          break;
        }
      }
    }
  }
  for (int i = 0; i < queries.num_panels(); ++i)
    if (first[static_cast<size_t>(i)] >= 0) found.emplace_back(i, first[static_cast<size_t>(i)]);
  return found;
}

std::vector<int> panels_inside(const Mesh& queries, const Mesh& body) {
  std::vector<int> inside;
  if (queries.num_panels() == 0 || body.num_panels() == 0) return inside;
  const std::vector<Triangle> tri = triangles(body);
  const Vec3 lo = body.nodes.rowwise().minCoeff(), hi = body.nodes.rowwise().maxCoeff();
  const Points q = panel_geometry(queries.nodes, queries.panels).centroids;
  for (int i = 0; i < queries.num_panels(); ++i) {
    const Vec3 x = q.col(i);
    if ((x.array() < lo.array()).any() || (x.array() > hi.array()).any()) continue;
    if (std::abs(winding_number(tri, body.nodes, x)) > 0.5) inside.push_back(i);
  }
  return inside;
}

}  // namespace fastwake
