#pragma once
// All vortex rings of a configuration (bound lattices and their wakes) seen as one set of physical
// segments, each listed once with the two rings it separates. A segment's net circulation is
// G[plus] − G[minus] (docs/cli.md, "Conventions": never four segments per ring).
//
// Global ring numbering: the bound rings of lattice 0, 1, … first, then the wake rings of wake
// 0, 1, …. Global nodes: lattice nodes, then wake nodes, in the same order.
#include <algorithm>
#include <bit>
#include <cmath>
#include <optional>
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

/// A plane every segment is mirrored in (ground effect, a symmetry plane; docs/theory.md, "Image
/// planes"): the image of a → b with circulation Γ is M a → M b with −Γ (M the reflection), so no
/// flow crosses the plane. `symmetry`: the images are the configuration's other half, whose loads
/// the totals include; otherwise a ground, whose images carry no loads.
struct ImagePlane {
  Vec3 point = Vec3::Zero();
  Vec3 normal = Vec3::UnitZ();  ///< unit, towards the modelled side
  bool symmetry = false;
  Vec3 reflect(const Vec3& x) const { return x - 2.0 * (x - point).dot(normal) * normal; }
  /// The reflection's linear part, I − 2nnᵀ.
  Mat3 linear() const { return Mat3::Identity() - 2.0 * normal * normal.transpose(); }
  /// Signed distance from the plane, positive on the modelled side.
  double distance(const Vec3& x) const { return (x - point).dot(normal); }
};

/// The image planes of a configuration: none, one (a ground or a symmetry plane), or a symmetry
/// plane with a ground perpendicular to it (half a symmetric aircraft near the ground).
/// Reflections in perpendicular planes commute, so a segment's images are its reflections in every
/// non-empty subset of the planes, 1 or 3 of them; each reflection reverses the circulation, so
/// the image in both planes has the segment's own.
struct ImagePlanes {
  std::vector<ImagePlane> planes;  ///< at most 2, and then perpendicular (read_case checks)

  bool empty() const { return planes.empty(); }
  /// Images per segment: 2^planes − 1.
  int count() const { return (1 << planes.size()) - 1; }
  /// Image k ∈ [1, count()]: x reflected in every plane i whose bit 1 << i is set in k.
  Vec3 reflect(int k, const Vec3& x) const {
    Vec3 y = x;
    for (size_t i = 0; i < planes.size(); ++i)
      if (k & (1 << i)) y = planes[i].reflect(y);
    return y;
  }
  /// Whether image k is made of an odd number of reflections (its circulation reversed).
  bool reversed(int k) const { return std::popcount(static_cast<unsigned>(k)) % 2 == 1; }
  /// The symmetry plane, or null.
  const ImagePlane* symmetry() const {
    for (const ImagePlane& p : planes)
      if (p.symmetry) return &p;
    return nullptr;
  }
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

  /// With image planes, fill_segments() and fill_bound_segments() append every segment's images
  /// after the segments themselves (image k of every segment after image k − 1's: 2× or 4× as many
  /// in all), and assemble_influence() adds the images' share.
  ImagePlanes images;

  bool is_bound(int ring) const { return ring >= 0 && ring < num_bound_rings; }
  /// Whether segment e lies in a symmetry plane (a half wing's root edge): it and its image are the
  /// same line with opposite circulations, an interior edge of the whole configuration whose net
  /// circulation is zero, so the loads leave it out.
  bool in_symmetry_plane(const Segment& e) const {
    const ImagePlane* m = images.symmetry();
    if (!m) return false;
    const Vec3 a = nodes.col(e.a), b = nodes.col(e.b);
    const double tol = 1e-12 * std::max(1.0, (b - a).norm());
    return std::abs(m->distance(a)) <= tol && std::abs(m->distance(b)) <= tol;
  }

  /// Copies the wakes' node positions (the same wakes, same sizes, as at build time) into `nodes`.
  void update_wake_nodes(const std::vector<WakeStrip>& wakes);

  /// SoA segments with net circulations G[plus] − G[minus] (G: one entry per global ring) and the
  /// core radii of `cores`, then (with `images`) their images in the same order, image by image.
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
