#include "core/closed_body.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>
#include <stdexcept>
#include <tuple>

namespace fastwake {

namespace {

Surface closed_surface(std::string name, std::string group, double radius) {
  Surface s;
  s.name = std::move(name);
  s.group = std::move(group);
  s.lifting = false;
  s.closed = true;
  s.chord = 2.0 * radius;
  return s;
}

}  // namespace

Surface make_sphere(const SphereParams& p, std::string name, std::string group) {
  if (!(p.radius > 0)) throw std::invalid_argument("sphere needs a positive radius");
  Surface s = closed_surface(std::move(name), std::move(group), p.radius);
  Mesh& m = s.mesh;
  if (p.mesh == SphereMesh::LatLong) {
    const int nt = p.latitude_panels, np = p.longitude_panels;
    if (nt < 2 || np < 3) throw std::invalid_argument("lat-long sphere needs >= 2 latitude and >= 3 longitude panels");
    // Node 0: the +z pole; then rings i = 1 … nt−1 of np nodes; last: the −z pole.
    m.nodes.resize(3, 2 + (nt - 1) * np);
    auto ring = [np](int i, int j) { return 1 + (i - 1) * np + (j % np); };
    const int south = 1 + (nt - 1) * np;
    m.nodes.col(0) = p.center + Vec3(0, 0, p.radius);
    m.nodes.col(south) = p.center - Vec3(0, 0, p.radius);
    for (int i = 1; i < nt; ++i) {
      const double th = kPi * i / nt;
      for (int j = 0; j < np; ++j) {
        const double ph = 2.0 * kPi * j / np;
        m.nodes.col(ring(i, j)) = p.center + p.radius * Vec3(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th));
      }
    }
    m.panels.resize(4, nt * np);
    int k = 0;
    // (i, j) → (i+1, j) → (i+1, j+1) → (i, j+1): down the meridian first, so the normal
    // e_θ × e_φ = e_r points out. The pole triangles repeat their last node.
    for (int j = 0; j < np; ++j) m.panels.col(k++) << 0, ring(1, j), ring(1, j + 1), ring(1, j + 1);
    for (int i = 1; i + 1 < nt; ++i)
      for (int j = 0; j < np; ++j) m.panels.col(k++) << ring(i, j), ring(i + 1, j), ring(i + 1, j + 1), ring(i, j + 1);
    for (int j = 0; j < np; ++j) m.panels.col(k++) << ring(nt - 1, j + 1), ring(nt - 1, j), south, south;
  } else {
    const int d = p.cube_divisions;
    if (d < 1) throw std::invalid_argument("cube sphere needs cube_divisions >= 1");
    // Faces: outward axis N and tangent axes U, V with U × V = N.
    const int faces[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 2, 0}, {1, 0, 2}, {2, 0, 1}, {2, 1, 0}};
    const double sign[6] = {1, -1, 1, -1, 1, -1};
    // Nodes are keyed by their integer position on the (2d)-cube so that face edges share nodes.
    std::map<std::tuple<int, int, int>, int> index;
    std::vector<Vec3> pts;
    auto coord = [d](int i) {  // equiangular: tan(π/4 · (2i/d − 1)), exact ±1 at the cube edges
      if (i == 0) return -1.0;
      if (i == d) return 1.0;
      return std::tan(0.25 * kPi * (2.0 * i / d - 1.0));
    };
    auto node = [&](int f, int a, int b) {
      int ijk[3];
      ijk[faces[f][0]] = sign[f] > 0 ? d : 0;
      ijk[faces[f][1]] = a;
      ijk[faces[f][2]] = b;
      auto [it, inserted] = index.try_emplace({ijk[0], ijk[1], ijk[2]}, static_cast<int>(pts.size()));
      if (inserted) pts.push_back(Vec3(coord(ijk[0]), coord(ijk[1]), coord(ijk[2])).normalized());
      return it->second;
    };
    std::vector<Eigen::Vector4i> quads;
    for (int f = 0; f < 6; ++f) {
      // For the −N faces swap U and V so that U × V still points out.
      for (int a = 0; a < d; ++a)
        for (int b = 0; b < d; ++b) {
          if (sign[f] > 0 ? (faces[f][1] + 1) % 3 == faces[f][2] : (faces[f][1] + 1) % 3 != faces[f][2])
            quads.emplace_back(node(f, a, b), node(f, a + 1, b), node(f, a + 1, b + 1), node(f, a, b + 1));
          else
            quads.emplace_back(node(f, a, b), node(f, a, b + 1), node(f, a + 1, b + 1), node(f, a + 1, b));
        }
    }
    m.nodes.resize(3, static_cast<Eigen::Index>(pts.size()));
    for (size_t i = 0; i < pts.size(); ++i) m.nodes.col(static_cast<Eigen::Index>(i)) = p.center + p.radius * pts[i];
    m.panels.resize(4, static_cast<Eigen::Index>(quads.size()));
    for (size_t i = 0; i < quads.size(); ++i) m.panels.col(static_cast<Eigen::Index>(i)) = quads[i];
  }
  return s;
}

namespace {

/// r/R of a body end at t ∈ [0, 1] (0: tip, 1: the cylinder), end length a, radius R.
double end_radius(BodyEnd e, double t, double a, double R) {
  t = std::clamp(t, 0.0, 1.0);
  switch (e) {
    case BodyEnd::Elliptic: return std::sqrt(std::max(0.0, 1.0 - (1.0 - t) * (1.0 - t)));
    case BodyEnd::Cone: return t;
    case BodyEnd::Ogive: {
      // Tangent ogive: a circular arc of radius ρ = (R² + a²)/(2R) tangent to the cylinder.
      const double rho = (R * R + a * a) / (2.0 * R);
      const double x = (1.0 - t) * a;  // distance from the cylinder junction
      return (std::sqrt(std::max(0.0, rho * rho - x * x)) + R - rho) / R;
    }
  }
  return 1.0;
}

}  // namespace

std::string FuselageParams::validate() const {
  if (!(length > 0) || !(max_diameter > 0)) return "length and max_diameter must be positive";
  if (!(nose_length > 0) || !(tail_length > 0) || nose_length + tail_length > length * (1 + 1e-12))
    return "nose_length and tail_length must be positive and together at most the length";
  if (!(height_ratio > 0)) return "height_ratio must be positive";
  if (axial_panels < 2 || circumferential_panels < 3) return "needs >= 2 axial and >= 3 circumferential panels";
  return {};
}

Surface make_fuselage(const FuselageParams& p, std::string name, std::string group) {
  if (const std::string e = p.validate(); !e.empty()) throw std::invalid_argument("fuselage: " + e);
  Surface s = closed_surface(std::move(name), std::move(group), 0.5 * p.length);
  s.chord = p.length;
  const int na = p.axial_panels, nc = p.circumferential_panels;
  const double R = 0.5 * p.max_diameter;
  Mesh& m = s.mesh;
  m.nodes.resize(3, 2 + (na - 1) * nc);
  auto ring = [nc](int i, int j) { return 1 + (i - 1) * nc + (j % nc); };
  const int tail = 1 + (na - 1) * nc;
  m.nodes.col(0) = p.origin;
  m.nodes.col(tail) = p.origin + Vec3(p.length, 0, 0);
  for (int i = 1; i < na; ++i) {
    const double x = p.length * 0.5 * (1.0 - std::cos(kPi * i / na));
    double r = R;
    if (x < p.nose_length) r = R * end_radius(p.nose, x / p.nose_length, p.nose_length, R);
    else if (x > p.length - p.tail_length) r = R * end_radius(p.tail, (p.length - x) / p.tail_length, p.tail_length, R);
    for (int j = 0; j < nc; ++j) {
      const double ph = 2.0 * kPi * j / nc;
      m.nodes.col(ring(i, j)) = p.origin + Vec3(x, r * std::cos(ph), p.height_ratio * r * std::sin(ph));
    }
  }
  // Around the +x axis: (i, j) → (i, j+1) → (i+1, j+1) → (i+1, j) has the normal
  // e_φ × e_x = e_r, outwards. The tip panels are triangles (the last node repeated).
  m.panels.resize(4, na * nc);
  int k = 0;
  for (int j = 0; j < nc; ++j) m.panels.col(k++) << ring(1, j), 0, ring(1, j + 1), ring(1, j + 1);
  for (int i = 1; i + 1 < na; ++i)
    for (int j = 0; j < nc; ++j) m.panels.col(k++) << ring(i, j), ring(i, j + 1), ring(i + 1, j + 1), ring(i + 1, j);
  for (int j = 0; j < nc; ++j) m.panels.col(k++) << ring(na - 1, j), ring(na - 1, j + 1), tail, tail;
  return s;
}

Surface make_closed_surface(Mesh mesh, std::string name, std::string group) {
  const double size = mesh.num_nodes() > 0 ? (mesh.nodes.rowwise().maxCoeff() - mesh.nodes.rowwise().minCoeff()).norm() : 1.0;
  Surface s = closed_surface(std::move(name), std::move(group), 0.5 * size);
  s.mesh = std::move(mesh);
  return s;
}

ClosedMeshCheck check_closed_mesh(const Mesh& m) {
  ClosedMeshCheck c;
  const Topology t = build_topology(m.panels, m.num_nodes());
  for (const Edge& e : t.edges)
    if (e.minus < 0) ++c.free_edges;
  c.misoriented_edges = static_cast<int>(t.misoriented_edges.size());
  c.nonmanifold_edges = static_cast<int>(t.nonmanifold_edges.size());
  for (int p = 0; p < m.num_panels(); ++p) {
    const Vec3 x1 = m.nodes.col(m.panels(0, p)), x2 = m.nodes.col(m.panels(1, p));
    const Vec3 x3 = m.nodes.col(m.panels(2, p)), x4 = m.nodes.col(m.panels(3, p));
    const Vec3 s = 0.5 * (x3 - x1).cross(x4 - x2);  // exact vector area of the panel's loop
    c.area_vector += s;
    c.total_area += s.norm();
    // Divergence theorem over the triangles (x1, x2, x3) and (x1, x3, x4).
    c.volume += (x1.dot(x2.cross(x3)) + x1.dot(x3.cross(x4))) / 6.0;
  }
  return c;
}

std::string ClosedMeshCheck::problem() const {
  std::ostringstream os;
  if (free_edges > 0) os << "the mesh is not closed: " << free_edges << " edges belong to one panel only";
  else if (nonmanifold_edges > 0) os << nonmanifold_edges << " edges are shared by more than two panels";
  else if (misoriented_edges > 0)
    os << "inconsistent normals: " << misoriented_edges
       << " edges are walked in the same direction by both of their panels (flip those panels' node order)";
  else if (!(area_vector.norm() <= 1e-9 * total_area))
    os << "the panel area vectors do not sum to zero (|sum| = " << area_vector.norm() << " of total area "
       << total_area << ")";
  else if (!(volume > 0))
    os << "the enclosed volume is " << volume
       << " (not positive): the normals point into the body; reverse every panel's node order";
  return os.str();
}

Points surface_gradient(const Lattice& L, const Eigen::VectorXd& f) {
  const int n = L.num_rings();
  Points g(3, n);
  for (int i = 0; i < n; ++i) {
    const Vec3 nrm = L.normals.col(i);
    const Vec3 t1 = nrm.unitOrthogonal(), t2 = nrm.cross(t1);
    Eigen::Matrix2d M = Eigen::Matrix2d::Zero();
    Eigen::Vector2d r = Eigen::Vector2d::Zero();
    for (int e = 0; e < 4; ++e) {
      const int q = L.topology.neighbours(e, i);
      if (q < 0) continue;
      const Vec3 d = L.control_points.col(q) - L.control_points.col(i);
      const double w = 1.0 / d.squaredNorm();
      const Eigen::Vector2d a(d.dot(t1), d.dot(t2));
      M += w * a * a.transpose();
      r += w * a * (f(q) - f(i));
    }
    const Eigen::Vector2d c = std::abs(M.determinant()) > 0 ? Eigen::Vector2d(M.ldlt().solve(r)) : Eigen::Vector2d::Zero();
    g.col(i) = c(0) * t1 + c(1) * t2;
  }
  return g;
}

// ∂Φ/∂t: the exterior potential is −G + c(t), and the constant c(t) is exactly what the ring
// circulations leave undetermined (§4.4): a pinned ring or GMRES' starting guess fixes it
// arbitrarily, so −∂G/∂t carries an arbitrary uniform pressure. That integrates to zero force on
// a closed surface but shifts Cp. Fixing c would need the exterior potential itself (solid-angle
// sums of every ring at every panel), so the term is left out, as in the thesis (§5.1): closed-body
// pressures are "static", exact for steady flow.
ClosedSurfaceFlow closed_surface_flow(const Lattice& L, const Eigen::VectorXd& G, const Points& relative_velocity,
                                      const Points& onset, double v_ref) {
  const int n = L.num_rings();
  const Points grad = surface_gradient(L, G);
  ClosedSurfaceFlow out;
  out.velocity.resize(3, n);
  out.cp.resize(n);
  for (int i = 0; i < n; ++i) {
    const Vec3 nrm = L.normals.col(i);
    const Vec3 v = relative_velocity.col(i);
    const Vec3 vs = (v - v.dot(nrm) * nrm) - 0.5 * Vec3(grad.col(i));
    out.velocity.col(i) = vs;
    out.cp(i) = (Vec3(onset.col(i)).squaredNorm() - vs.squaredNorm()) / (v_ref * v_ref);
  }
  return out;
}

}  // namespace fastwake
