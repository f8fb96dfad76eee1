#include "core/intersections.hpp"

#include <algorithm>
#include <array>
#include <cmath>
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

double orient(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d) { return (b - a).cross(c - a).dot(d - a); }

// The segment pq passes from one side of triangle abc's plane strictly to the other, through the
// closed triangle (its edges included: a crossing exactly on the diagonal of a quadrilateral panel
// counts). An end point on the plane is touching, not crossing.
bool segment_crosses(const Vec3& p, const Vec3& q, const Vec3& a, const Vec3& b, const Vec3& c) {
  const double sp = orient(a, b, c, p), sq = orient(a, b, c, q);
  if (!((sp > 0 && sq < 0) || (sp < 0 && sq > 0))) return false;
  const double s1 = orient(p, q, a, b), s2 = orient(p, q, b, c), s3 = orient(p, q, c, a);
  return (s1 >= 0 && s2 >= 0 && s3 >= 0) || (s1 <= 0 && s2 <= 0 && s3 <= 0);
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

// Closest distance from x to triangle abc (the closest-point regions of the triangle).
double distance_to_triangle(const Vec3& x, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ax = x - a;
  const double d1 = ab.dot(ax), d2 = ac.dot(ax);
  if (d1 <= 0 && d2 <= 0) return ax.norm();
  const Vec3 bx = x - b;
  const double d3 = ab.dot(bx), d4 = ac.dot(bx);
  if (d3 >= 0 && d4 <= d3) return bx.norm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (x - (a + d1 / (d1 - d3) * ab)).norm();
  const Vec3 cx = x - c;
  const double d5 = ab.dot(cx), d6 = ac.dot(cx);
  if (d6 >= 0 && d5 <= d6) return cx.norm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (x - (a + d2 / (d2 - d6) * ac)).norm();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) return (x - (b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b))).norm();
  const double den = 1 / (va + vb + vc);
  return (x - (a + ab * (vb * den) + ac * (vc * den))).norm();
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
  const std::vector<Triangle> tri = triangles(m);
  Points centres(3, static_cast<Eigen::Index>(tri.size()));
  double reach = 0;  // the largest distance from a triangle's centre to its corners
  for (size_t k = 0; k < tri.size(); ++k) {
    const Vec3 c = (m.nodes.col(tri[k].v[0]) + m.nodes.col(tri[k].v[1]) + m.nodes.col(tri[k].v[2])) / 3;
    centres.col(static_cast<Eigen::Index>(k)) = c;
    for (int v : tri[k].v) reach = std::max(reach, (m.nodes.col(v) - c).norm());
  }
  const Points q = panel_geometry(queries.nodes, queries.panels).centroids;
  const NeighbourLists near = radius_neighbours(centres, q, reach + tolerance);
  for (int i = 0; i < queries.num_panels(); ++i)
    for (int k = near.offset[static_cast<size_t>(i)]; k < near.offset[static_cast<size_t>(i) + 1]; ++k) {
      const Triangle& t = tri[static_cast<size_t>(near.index[static_cast<size_t>(k)])];
      if (distance_to_triangle(q.col(i), m.nodes.col(t.v[0]), m.nodes.col(t.v[1]), m.nodes.col(t.v[2])) <= tolerance) {
        found.emplace_back(i, t.panel);
        break;
      }
    }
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
