#include "core/sections.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/geometry.hpp"

namespace fastwake {

namespace {

constexpr double kTwoPi = 2.0 * kPi;

/// The unit chordwise tangent of panel (i, j) (leading to trailing edge) made normal to n.
Vec3 chord_tangent(const Points& x, const StructuredGrid& g, int i, int j, const Vec3& n) {
  Vec3 t = x.col(g.node(i + 1, j)) + x.col(g.node(i + 1, j + 1)) - x.col(g.node(i, j)) - x.col(g.node(i, j + 1));
  t -= t.dot(n) * n;
  return t.normalized();
}

}  // namespace

std::vector<StripGeometry> strip_geometry(const Surface& surf) {
  std::vector<StripGeometry> out;
  if (!surf.grid) return out;
  const StructuredGrid g = *surf.grid;
  const Points& x = surf.mesh.nodes;
  const PanelGeometry pg = panel_geometry(x, surf.mesh.panels);
  for (int j = 0; j < g.spanwise; ++j) {
    StripGeometry st;
    const Vec3 le = 0.5 * (x.col(g.node(0, j)) + x.col(g.node(0, j + 1)));
    const Vec3 te = 0.5 * (x.col(g.node(g.chordwise, j)) + x.col(g.node(g.chordwise, j + 1)));
    st.chord = (te - le).norm();
    st.quarter_chord = le + 0.25 * (te - le);
    const Vec3 span = x.col(g.node(0, j + 1)) - x.col(g.node(0, j));
    st.span = span.normalized();
    // Kutta–Joukowski on the strip's leading bound segment l, between nodes (0, j) and (0, j + 1)
    // in the ring's own loop order (a cw blade walks its loops the other way): with the onset along
    // the chordwise tangent t, F ∝ Γ t × l.
    double lift = 0;
    for (int i = 0; i < g.chordwise; ++i) {
      const int p = g.panel(i, j);
      const Vec3 n = pg.normals.col(p);
      const Vec3 t = chord_tangent(x, g, i, j, n);
      const auto q = surf.mesh.panels.col(p);
      Vec3 l = Vec3::Zero();
      for (int k = 0; k < 4; ++k) {
        const int a = q(k), b = q((k + 1) % 4);
        if (a == g.node(0, j) && b == g.node(0, j + 1)) l = span;
        if (a == g.node(0, j + 1) && b == g.node(0, j)) l = -span;
      }
      if (i == 0) lift = t.cross(l).dot(n);
      st.area += pg.areas(p);
    }
    st.lift_sign = lift >= 0 ? 1.0 : -1.0;
    out.push_back(st);
  }
  return out;
}

double strip_cl(const StripGeometry& g, double gamma, double V) {
  return V > 0 ? g.lift_sign * 2.0 * gamma / (V * g.chord) : 0.0;
}

ViscousCorrection::ViscousCorrection(const std::vector<Surface>& surfaces, const std::vector<Lattice>& lattices,
                                     const std::vector<int>& offsets, const ViscousOptions& options)
    : opt_(options) {
  int rings = 0;
  for (size_t s = 0; s < surfaces.size(); ++s) rings = std::max(rings, offsets[s] + lattices[s].num_rings());
  tangents_ = Points::Zero(3, rings);
  for (size_t s = 0; s < surfaces.size(); ++s) {
    const Surface& surf = surfaces[s];
    if (!surf.viscous_correction || !surf.lifting || surf.closed) continue;
    if (!surf.grid || !surf.polar)
      throw std::invalid_argument("viscous correction of surface '" + surf.name + "': it needs a structured grid and a section polar");
    const StructuredGrid g = *surf.grid;
    const Points& x = surf.mesh.nodes;
    const Lattice& L = lattices[s];
    const std::vector<StripGeometry> geometry = strip_geometry(surf);
    for (int j = 0; j < g.spanwise; ++j) {
      SectionStrip st;
      st.surface = static_cast<int>(s);
      st.first_ring = offsets[s] + g.panel(0, j);
      st.stride = g.spanwise;
      st.rings = g.chordwise;
      st.geometry = geometry[static_cast<size_t>(j)];
      for (int i = 0; i < g.chordwise; ++i) {
        const int p = g.panel(i, j);
        tangents_.col(offsets[s] + p) = chord_tangent(x, g, i, j, L.normals.col(p));
      }
      strips_.push_back(st);
      polar_.push_back(surf.polar.get());
      zero_lift_.push_back(surf.zero_lift_angle);
      viscosity_.push_back(surf.kinematic_viscosity);
    }
  }
}

void ViscousCorrection::correct_rhs(const Points& onset, const Points& tangents, Eigen::VectorXd& rhs) const {
  for (const SectionStrip& st : strips_) {
    if (st.delta_alpha == 0.0) continue;
    for (int i = 0; i < st.rings; ++i) {
      const int r = st.first_ring + i * st.stride;
      rhs(r) -= st.delta_alpha * Vec3(onset.col(r)).dot(Vec3(tangents.col(r)));
    }
  }
}

double ViscousCorrection::update(const Eigen::VectorXd& G, const Points& onset, const Points& tangents,
                                 const Points& normals) {
  double worst = 0;
  for (size_t k = 0; k < strips_.size(); ++k) {
    SectionStrip& st = strips_[k];
    // The in-plane onset speed, averaged (in its square) over the strip's rings.
    double v2 = 0;
    for (int i = 0; i < st.rings; ++i) {
      const int r = st.first_ring + i * st.stride;
      const Vec3 v = onset.col(r), t = tangents.col(r), n = normals.col(r);
      v2 += std::pow(v.dot(t), 2) + std::pow(v.dot(n), 2);
    }
    const double V = std::sqrt(v2 / st.rings);
    const double gamma = G(st.first_ring + (st.rings - 1) * st.stride);
    st.cl_lattice = strip_cl(st.geometry, gamma, V);
    st.alpha = st.cl_lattice / kTwoPi + zero_lift_[k] - st.delta_alpha;
    st.reynolds = viscosity_[k] > 0 ? V * st.geometry.chord / viscosity_[k] : 0.0;
    st.cl_polar = polar_[k]->cl_at_alpha(st.alpha * 180.0 / kPi, st.reynolds);
    worst = std::max(worst, std::abs(st.cl_polar - st.cl_lattice));
  }
  if (worst > opt_.tolerance)
    for (SectionStrip& st : strips_)
      st.delta_alpha = std::clamp(st.delta_alpha + opt_.relaxation * (st.cl_polar - st.cl_lattice) / kTwoPi,
                                  -kMaxDeltaAlpha, kMaxDeltaAlpha);
  return worst;
}

void ViscousCorrection::record(int iterations, double residual) {
  ++stats_.solves;
  stats_.iterations += iterations;
  stats_.last_iterations = iterations;
  if (residual > opt_.tolerance) ++stats_.unconverged;
  stats_.residual = residual;
  stats_.max_delta_alpha = 0;
  for (const SectionStrip& st : strips_) stats_.max_delta_alpha = std::max(stats_.max_delta_alpha, std::abs(st.delta_alpha));
}

}  // namespace fastwake

namespace fastwake {

std::vector<double> ViscousCorrection::state() const {
  std::vector<double> v;
  for (const SectionStrip& s : strips_) v.insert(v.end(), {s.delta_alpha, s.alpha, s.cl_lattice, s.cl_polar, s.reynolds});
  return v;
}

void ViscousCorrection::set_state(const std::vector<double>& v, const ViscousStats& stats) {
  if (v.size() != 5 * strips_.size())
    throw std::invalid_argument("viscous correction: state of " + std::to_string(v.size() / 5) + " strips, the case has " +
                                std::to_string(strips_.size()));
  for (size_t i = 0; i < strips_.size(); ++i) {
    SectionStrip& s = strips_[i];
    s.delta_alpha = v[5 * i];
    s.alpha = v[5 * i + 1];
    s.cl_lattice = v[5 * i + 2];
    s.cl_polar = v[5 * i + 3];
    s.reynolds = v[5 * i + 4];
  }
  stats_ = stats;
}

}  // namespace fastwake
