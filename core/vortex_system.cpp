#include "core/vortex_system.hpp"

#include <stdexcept>

namespace fastwake {

VortexSystem build_vortex_system(const std::vector<Lattice>& lattices, const std::vector<WakeStrip>& wakes) {
  if (wakes.size() != lattices.size())
    throw std::invalid_argument("build_vortex_system: one wake entry per lattice is required");
  VortexSystem sys;
  int nodes = 0, rings = 0;
  for (const Lattice& L : lattices) {
    sys.lattice_node_offset.push_back(nodes);
    sys.bound_offset.push_back(rings);
    nodes += static_cast<int>(L.nodes.cols());
    rings += L.num_rings();
  }
  sys.num_bound_rings = rings;
  for (const WakeStrip& w : wakes) {
    sys.wake_node_offset.push_back(nodes);
    sys.wake_offset.push_back(rings);
    nodes += static_cast<int>(w.nodes.cols());
    sys.num_wake_nodes += static_cast<int>(w.nodes.cols());
    rings += w.num_rings();
  }
  sys.num_rings = rings;
  sys.nodes.resize(3, nodes);

  const int nl = static_cast<int>(lattices.size());
  std::vector<int> bound_segment_offset;
  for (int s = 0; s < nl; ++s) {
    const Lattice& L = lattices[static_cast<size_t>(s)];
    bound_segment_offset.push_back(static_cast<int>(sys.segments.size()));
    const int no = sys.lattice_node_offset[static_cast<size_t>(s)], ro = sys.bound_offset[static_cast<size_t>(s)];
    sys.nodes.middleCols(no, L.nodes.cols()) = L.nodes;
    for (const Edge& e : L.topology.edges)
      sys.segments.push_back({e.a + no, e.b + no, e.plus + ro, e.minus >= 0 ? e.minus + ro : -1, s});
  }
  for (int s = 0; s < nl; ++s) {
    const WakeStrip& w = wakes[static_cast<size_t>(s)];
    if (w.width == 0 || w.rows() == 0) continue;
    const Lattice& L = lattices[static_cast<size_t>(s)];
    if (static_cast<size_t>(w.width) != L.trailing_edge.size())
      throw std::invalid_argument("wake width does not match its surface's trailing edge");
    const int no = sys.wake_node_offset[static_cast<size_t>(s)], ro = sys.wake_offset[static_cast<size_t>(s)];
    sys.nodes.middleCols(no, w.nodes.cols()) = w.nodes;
    const Quads q = w.rings();
    const Topology t = build_topology(q, static_cast<int>(w.nodes.cols()));
    for (const Edge& e : t.edges) {
      const bool leading = e.a < w.width && e.b < w.width;  // both nodes in row 0
      if (leading) {
        // Merge into the bound trailing-edge segment: wake ring (0, k) walks it backwards.
        const int k = std::min(e.a, e.b);
        const int bound_seg = bound_segment_offset[static_cast<size_t>(s)] +
                              L.trailing_edge_edges[static_cast<size_t>(k)];
        auto& b = sys.segments[static_cast<size_t>(bound_seg)];
        if (b.minus != -1)
          throw std::invalid_argument("trailing-edge segment is shared by two bound rings");
        b.minus = e.plus + ro;
        continue;
      }
      if (w.dropped_column >= 0 && e.a % w.width == w.dropped_column && e.b % w.width == w.dropped_column)
        continue;  // no root vortex: the trailing filaments of this column are left out
      const double age = 0.5 * static_cast<double>(e.a / w.width + e.b / w.width);
      sys.segments.push_back({e.a + no, e.b + no, e.plus + ro, e.minus >= 0 ? e.minus + ro : -1, nl + s, age});
      ++sys.num_wake_segments;
    }
  }
  return sys;
}

void VortexSystem::update_wake_nodes(const std::vector<WakeStrip>& wakes) {
  if (wakes.size() != wake_node_offset.size())
    throw std::invalid_argument("VortexSystem::update_wake_nodes: not the wakes the system was built from");
  for (size_t s = 0; s < wakes.size(); ++s)
    if (wakes[s].width > 0 && wakes[s].rows() > 0)
      nodes.middleCols(wake_node_offset[s], wakes[s].nodes.cols()) = wakes[s].nodes;
}

namespace {

// fill_segments() of the first `count` segments of sys.
void fill_first(const VortexSystem& sys, size_t count, const Eigen::VectorXd& G, const CoreRadii& cores,
                Segments& out) {
  const int images = sys.images.count();
  out.resize(static_cast<size_t>(1 + images) * count);
  for (size_t i = 0; i < count; ++i) {
    const VortexSystem::Segment& s = sys.segments[i];
    const double g = (s.plus >= 0 ? G(s.plus) : 0.0) - (s.minus >= 0 ? G(s.minus) : 0.0);
    const double rc = sys.is_bound(s.plus) ? cores.bound : cores.wake_at(s.age);
    const Vec3 a = sys.nodes.col(s.a), b = sys.nodes.col(s.b);
    out.set(i, a, b, g, rc);
    for (int k = 1; k <= images; ++k)
      out.set(static_cast<size_t>(k) * count + i, sys.images.reflect(k, a), sys.images.reflect(k, b),
              sys.images.reversed(k) ? -g : g, rc);
  }
}

}  // namespace

void VortexSystem::fill_segments(const Eigen::VectorXd& G, const CoreRadii& cores, Segments& out) const {
  fill_first(*this, segments.size(), G, cores, out);
}

void VortexSystem::fill_bound_segments(const Eigen::VectorXd& G, const CoreRadii& cores, Segments& out) const {
  fill_first(*this, segments.size() - static_cast<size_t>(num_wake_segments), G, cores, out);
}

Eigen::VectorXd gather_circulations(const VortexSystem& sys, const std::vector<Eigen::VectorXd>& bound,
                                    const std::vector<WakeStrip>& wakes) {
  Eigen::VectorXd G(sys.num_rings);
  for (size_t s = 0; s < bound.size(); ++s) G.segment(sys.bound_offset[s], bound[s].size()) = bound[s];
  for (size_t w = 0; w < wakes.size(); ++w)
    if (wakes[w].num_rings() > 0) G.segment(sys.wake_offset[w], wakes[w].num_rings()) = wakes[w].gamma;
  return G;
}

}  // namespace fastwake
