#pragma once
// All vortex rings of a configuration (bound lattices and their wakes) seen as one set of physical
// segments, each listed once with the two rings it separates. A segment's net circulation is
// G[plus] − G[minus] (docs/cli.md, "Conventions": never four segments per ring).
//
// Global ring numbering: the bound rings of lattice 0, 1, … first, then the wake rings of wake
// 0, 1, …. Global nodes: lattice nodes, then wake nodes, in the same order.
#include <vector>

#include "core/surface.hpp"
#include "core/vortex.hpp"
#include "core/wake.hpp"

namespace fastwake {

/// Core radius of every segment: `bound` on bound segments; on wake segments `wake`, grown by viscous
/// diffusion with the segment's age when `growth` > 0 (diffused_core_radius(), core/vortex.hpp).
struct CoreRadii {
  double bound = 0;
  double wake = 0;
  double growth = 0;  ///< d(rc²)/dt of wake segments, 4·α·δ·ν (length²/time); 0: constant cores
  double dt = 0;      ///< time per wake row (the time step)

  /// Core radius of a wake segment `age` steps old.
  double wake_at(double age) const { return growth > 0 ? diffused_core_radius(wake, growth, age * dt) : wake; }
};

struct VortexSystem {
  struct Segment {
    int a = -1, b = -1;         ///< global node indices, a→b in the loop direction of `plus`
    int plus = -1, minus = -1;  ///< global ring indices; minus = −1 on a free edge
    int sheet = -1;             ///< index of the lattice (or num_lattices + wake index) it belongs to
    /// Wake segments: steps since its midpoint left the trailing edge (row r of its strip has age r;
    /// a trailing filament piece from row r to r + 1 has r + 1/2). Bound segments: 0.
    double age = 0;
  };
  /// Every node's position, lattices then wakes. Derived: a copy of the lattices' and wakes' own
  /// nodes (they own the positions), made by build_vortex_system() and refreshed by
  /// update_wake_nodes() when the wake moves without changing its topology.
  Points nodes;
  std::vector<Segment> segments;
  std::vector<int> bound_offset;       ///< per lattice: first global ring
  std::vector<int> wake_offset;        ///< per wake: first global ring
  std::vector<int> lattice_node_offset, wake_node_offset;
  int num_bound_rings = 0;
  int num_rings = 0;
  int num_wake_nodes = 0;
  int num_wake_segments = 0;

  bool is_bound(int ring) const { return ring >= 0 && ring < num_bound_rings; }

  /// Copies the wakes' node positions (the same wakes, same sizes, as at build time) into `nodes`.
  void update_wake_nodes(const std::vector<WakeStrip>& wakes);

  /// SoA segments with net circulations G[plus] − G[minus] (G: one entry per global ring) and the
  /// core radii of `cores`.
  void fill_segments(const Eigen::VectorXd& G, const CoreRadii& cores, Segments& out) const;
  /// fill_segments() of the bound segments alone: the first segments.size() − num_wake_segments,
  /// the lattices' edges (trailing edges included), listed before every wake segment.
  void fill_bound_segments(const Eigen::VectorXd& G, const CoreRadii& cores, Segments& out) const;
};

/// wakes[s] belongs to lattices[s]; a wake of width 0 means the surface sheds none.
VortexSystem build_vortex_system(const std::vector<Lattice>& lattices, const std::vector<WakeStrip>& wakes);

/// Global ring circulations from per-lattice bound circulations and per-wake circulations.
Eigen::VectorXd gather_circulations(const VortexSystem& sys, const std::vector<Eigen::VectorXd>& bound,
                                    const std::vector<WakeStrip>& wakes);

}  // namespace fastwake
