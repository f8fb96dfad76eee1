#pragma once
// Adaptive octree over straight vortex segments, keyed by the segments' midpoints.
//
// Construction is deterministic: midpoints are quantised to 21 bits per axis inside their bounding
// cube, interleaved into 63-bit Morton keys and sorted by (key, original index); a cell holding
// more than `leaf_size` segments is split into its non-empty octants. The segments are copied into
// tree order (`segments()`), so every cell owns the contiguous range [begin, end) of that copy.
//
// A cell's centre is the centre of the bounding box of its segments' END POINTS and its radius the
// largest distance from that centre to any end point, so the sphere (centre, radius) contains every
// segment of the cell entirely — the far-field expansion converges outside it.
//
// Layout: cells in breadth-first order; the children of a cell are contiguous
// (first_child … first_child + child_count − 1) and always come after their parent; levels are
// contiguous ranges `level_begin(l) … level_begin(l+1)`. An upward pass runs from the last level to
// the root, each level in parallel.
#include <cstdint>
#include <vector>

#include "core/types.hpp"
#include "core/vortex.hpp"

namespace fastwake {

struct OctreeCell {
  Vec3 centre = Vec3::Zero();
  double radius = 0;   ///< covers every end point of the cell's segments
  double rc_max = 0;   ///< largest core radius among the cell's segments
  double rc_cut = 0;   ///< largest core radius among the cell's pieces of cut segments (0: none)
  int begin = 0, end = 0;  ///< segment range in tree order
  int first_child = -1, child_count = 0;  ///< child_count = 0: leaf
  int parent = -1, level = 0;

  bool is_leaf() const { return child_count == 0; }
  int size() const { return end - begin; }
};

/// Morton keys (21 bits per axis, x in the lowest bit of each triple) of points inside the cube of
/// side `side` with lower corner `lo`. Points outside are clamped.
uint64_t morton_key(const Vec3& p, const Vec3& lo, double side);

/// The permutation that sorts the columns of `points` by Morton key within their bounding cube,
/// ties broken by index (deterministic).
std::vector<int> morton_order(const Points& points);

class Octree {
 public:
  Octree() = default;
  /// Builds the tree over `segments`; leaf_size ≥ 1.
  Octree(const Segments& segments, int leaf_size);
  /// Builds the tree over target points (the FMM's target tree): each point is a zero-length
  /// segment a = b with Γ = 0 and no core, so cells cover their points and segments().ax/ay/az are
  /// the points in tree order.
  Octree(const Points& points, int leaf_size);
  /// Rebuilds the tree in place (reusing its memory) over `segments`, or, with `pieces`, over the
  /// segments cut into equal collinear pieces, segment i into pieces[i + 1] − pieces[i] of them
  /// (pieces[0] = 0; the pieces split_long_segments makes, bit for bit, without a copy of them
  /// besides the one in tree order). order() then counts the pieces in that cut order. `source`
  /// (if given) receives, per tree-order segment, the index in `segments` it is or was cut from.
  void build(const Segments& segments, int leaf_size, const std::vector<size_t>* pieces = nullptr,
             std::vector<int>* source = nullptr);

  const std::vector<OctreeCell>& cells() const { return cells_; }
  const OctreeCell& cell(int i) const { return cells_[static_cast<size_t>(i)]; }
  /// The segments in tree order.
  const Segments& segments() const { return sorted_; }
  /// Their circulations, writable: Γ takes no part in the tree's structure, so a plan sets them
  /// anew for each evaluation (fmm/fmm.hpp, FmmPlan).
  std::vector<double>& circulations() { return sorted_.gamma; }
  /// order()[i] = original index of the i-th segment in tree order.
  const std::vector<int>& order() const { return order_; }
  int levels() const { return static_cast<int>(level_begin_.size()) - 1; }
  /// Cells of level l are [level_begin(l), level_begin(l + 1)).
  int level_begin(int l) const { return level_begin_[static_cast<size_t>(l)]; }
  int leaf_size() const { return leaf_size_; }
  bool empty() const { return cells_.empty(); }

 private:
  std::vector<OctreeCell> cells_;
  std::vector<int> order_;
  std::vector<int> level_begin_;
  Segments sorted_;
  int leaf_size_ = 0;
};

}  // namespace fastwake

namespace fastwake {

/// Writes to `out` the segments of `in` with every segment longer than max_length cut into
/// ⌈length / max_length⌉ equal collinear pieces of the same Γ and rc (in order, pieces of a segment
/// contiguous). The kernel's velocity depends on a target's distance from the segment's line and on
/// the cosines to its end points only (core/vortex.hpp), so the pieces' velocities sum to the
/// segment's: the split changes results by rounding only. Returns the number of pieces added.
/// `origin` (if given) receives, per piece, the index of the segment of `in` it was cut from.
long split_long_segments(const Segments& in, double max_length, Segments& out, std::vector<int>* origin = nullptr);

/// The median over the leaves of `tree` of the diagonal of the bounding box of the leaf's segment
/// midpoints: the size a leaf would have if its segments were points (0 for an empty tree).
double median_leaf_extent(const Octree& tree);
/// The same value for Octree(segments, leaf_size) without building it (no copy of the segments
/// into tree order, no cell geometry): the fast evaluators' source_tree() needs only this number
/// from the unsplit tree.
double median_leaf_extent(const Segments& segments, int leaf_size);

/// The length of the longest segment of s.
double longest_segment(const Segments& s);

/// The fast evaluators' source tree. A segment much longer than the leaves are wide makes every
/// cell holding it as wide as the segment, so nothing near it is ever far (a free wake stretched
/// over many revolutions has segments longer than the rotor radius). When some segment is longer
/// than split_factor × median_leaf_extent(segments, leaf_size) (the leaves of the tree over
/// `segments`, found without building it), the tree is built over the segments cut to that length
/// (split_long_segments: exact to rounding; the pieces are made in tree order directly), else over `segments`. split_factor = 0 never splits.
/// `pieces` (if given) receives the number of pieces added; `source` (if given), per segment of
/// the tree in tree order, the index in `segments` of the segment it is (or was cut from).
/// No segment is cut when the split length would be below `min_length` (the fast evaluators pass
/// the cut pieces' core reach, cut_core_factor() · the largest core: shorter pieces than that
/// would all be summed exactly near a core, and cutting would only add work).
Octree source_tree(const Segments& segments, int leaf_size, double split_factor, long* pieces = nullptr,
                   std::vector<int>* source = nullptr, double min_length = 0);
/// source_tree() into `tree`, reusing its memory.
void build_source_tree(Octree& tree, const Segments& segments, int leaf_size, double split_factor,
                       long* pieces = nullptr, std::vector<int>* source = nullptr, double min_length = 0);

}  // namespace fastwake
