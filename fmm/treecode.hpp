#pragma once
// Barnes–Hut treecode for the velocity of straight vortex segments (docs/theory.md, "Fast evaluators").
//
// Sources: an Octree over the segment midpoints (fmm/octree.hpp) with exact multipole moments of
// the vector potential per cell (fmm/expansion.hpp: P2M at the leaves, M2M up the tree).
// Targets: sorted by Morton key and grouped in blocks of kTargetBlock; each block is bounded by a
// sphere and walks the tree once. A cell is taken as a multipole for the whole block when, with
// d = min_t |c_cell − x_t| the smallest distance of a block target from the cell centre (the
// sphere's bound |c_cell − c_block| − r_block decides where it can; Acceptance),
//   r_cell < θ · d   (the expansion error is ~ θ^(p+1))   and   d − r_cell > core_factor · rc_max(cell),
// the second because the far field is the singular law, while a Vatistas core changes the kernel
// by a factor 1 − (rc/h)^(2n)/n + …, i.e. by less than ε beyond h = (nε)^(−1/(2n)) rc
// (≈ 27 rc at ε = 1e-6, n = 2); d − r_cell is the smallest distance from a block target to any
// segment of the cell (measured: with d alone, large cells at θ = 0.5 bring segments to d/2 and the
// core error to 30× the tolerance on a helical wake). Otherwise the cell is opened; leaves that are not accepted are
// summed exactly with the shared P2P block kernel (fmm/p2p.hpp) and the evaluator's SegmentKernel.
// Cells holding pieces of cut segments (segment_split) also need d − r_cell beyond the pieces' own
// core reach (cut_core_factor()).
// An accepted cell's expansion is truncated to the order its own separation needs
// (VelocityVisitor), as in the FMM's leaf walks.
//
// Determinism: the traversal visits cells in a fixed depth-first order, so each target's sum runs
// over the same terms in the same order for any thread count (OpenMP over target blocks).
// The hot loop (traversal) allocates nothing: per-thread scratch is sized before it.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "fmm/evaluator.hpp"
#include "fmm/expansion.hpp"
#include "fmm/octree.hpp"

namespace fastwake {

struct TreecodeOptions {
  double tolerance = 1e-6;  ///< requested relative L2 error against direct summation
  int order = -1;           ///< expansion order p; < 0: chosen from the tolerance
  double theta = 0;         ///< opening angle; 0: chosen from the tolerance
  int leaf_size = 0;        ///< most segments per leaf; 0: default
  int min_far_size = -1;    ///< smallest cell taken as a multipole; < 0: from the order (cost balance)
  /// ε of the core criterion as a fraction of the tolerance (see treecode_parameters()).
  double core_fraction = 1.0 / 30;
  /// Segments longer than segment_split × the median leaf width are cut into pieces for the fast
  /// evaluators (source_tree() in fmm/octree.hpp; exact to rounding); 0: never (the default).
  /// Measured (the git history of bench/README.md, "A real free wake"): 2 halves the FMM's counted work on a 25-revolution free hover
  /// wake at tolerance 1e-3 and cuts it by 13 % at 1e-4, but nearly doubles it on a small, dense
  /// cloud of long segments (tests/fmm_test.cpp), so it is an option, not a default.
  double segment_split = 0;
  /// Empty when valid, else what is wrong.
  std::string validate() const;
};

/// Cost of one M2P (SegmentExpansion::evaluate for a block of targets) in exact P2P interactions
/// per target lane, truncated to order p': kM2pCostPerCall + kM2pCostPerTerm ·
/// harmonic_term_count(p' + 1) (the folded curl form's (p' + 2)² terms; the same at every order).
/// Measured with bench/operator_benchmark on 1 thread of an AMD EPYC (Zen 5), 14 Dec 2026, against
/// P2P/48 in the same runs (1.00–1.03 ns per interaction): M2P/2 … 12 fit 32 ns + 1.55 ns per term
/// to within 8 % (M2P/10 249–260 ns, M2P/7 161–170 ns), i.e. 3.9 per call and 0.19 per term and
/// lane; M2P/14 runs 6–11 % above the fit.
inline constexpr double kM2pCostPerTerm = 0.19;
inline constexpr double kM2pCostPerCall = 4.0;

/// Smallest multipole cell of both fast evaluators (the default `min_far_size`): the cost balance
/// with a margin. A cell whose exact sum costs less than 1.5 × its M2P at full order,
/// 1.5 · (kM2pCostPerCall + kM2pCostPerTerm · harmonic_term_count(p + 1)) segments (47 at
/// p = 10, 29 at p = 7, 16 at p = 4, 13 at p = 3), is summed exactly, and gets no moments. The
/// margin pays for what a multipole cell costs besides its M2Ps: moments and curl form in memory
/// (10 KB at p = 10), its M2M shift and its M2Ls. Scanned on the rotor wake at 10⁶ segments, 2
/// threads, Zen 5 (`evaluator_sweep --sizes 1e6 --min-far-size M`; docs/performance.md; the scan itself in the git history of bench/README.md, "The harmonic
/// curl form"; two rounds): at 1e-6 (p = 10) M = 31, 48, 64 took 3.79–3.94, 3.60–3.78, 3.76–3.91 s
/// with peak RSS 611, 518, 490 MB; at 1e-4 (p = 7) M = 19, 30, 45 took 1.78–1.91, 1.87–1.92,
/// 1.89–1.98 s with 515, 435, 392 MB. On the step-1800 free wake of the long-wake case (p = 3,
/// θ = 0.8) 13 against 9: 0.41–0.43 s against 0.44–0.46 s, 233 against 245 MB.
inline int default_min_far_size(int order) {
  return static_cast<int>(1.5 * (kM2pCostPerCall + kM2pCostPerTerm * harmonic_term_count(order + 1)));
}

/// The lowest order the tolerance picks (both fast evaluators; an explicit `order` may go lower).
/// The error model C·θ^(p+1) with C ≈ 0.01 holds from p = 2 on, but at p = 1 C is 0.04–0.1
/// (measured at tolerance 1e-2, θ = 0.5, 2·10⁴ segments: relative L2 errors 1.3e-2 on the rotor
/// wake and 2.2e-2 on coaxial rings against 3.1e-3 and 3.5e-3 at p = 2), so tolerances from 5e-3
/// up, which the model gave p = 1, would not be met.
inline constexpr int kLowestOrder = 2;

/// The resolved settings (options with the tolerance-driven defaults filled in).
struct TreecodeParameters {
  int order = 0;
  double theta = 0;
  int leaf_size = 0;
  double core_epsilon = 0;  ///< ε of the core criterion (core_fraction · tolerance)
  double tolerance = 0;     ///< the requested tolerance (the cut pieces' core rule, cut_core_factor())
  int min_far_size = 0;     ///< smallest cell evaluated by its multipole (cost balance)
  double segment_split = 0;  ///< TreecodeOptions::segment_split
};

/// Fills in order/θ/leaf size from the tolerance (measured: tests/treecode_test.cpp, bench/README)
/// unless overridden. Throws std::invalid_argument when options.validate() fails.
TreecodeParameters treecode_parameters(const TreecodeOptions& options);

/// Distance (in units of the core radius) beyond which the kernel's core changes a segment's
/// velocity by less than epsilon relative: (nε)^(−1/(2n)) for Vatistas n, 1 for Rankine and
/// cut-off (singular outside the core), 0 for the singular law.
double core_distance_factor(const SegmentKernel& kernel, double epsilon);

/// A ball containing a block of targets, and optionally the block's kTargetBlock targets themselves.
struct TargetSphere {
  Vec3 centre = Vec3::Zero();
  double radius = 0;
  /// The block's targets (kTargetBlock lanes each, padding included), or null: the ball alone.
  const double *x = nullptr, *y = nullptr, *z = nullptr;

  /// A lower bound on the distance from p to the block's targets: the exact smallest distance when
  /// the targets are set, else the distance to the ball (negative inside it).
  double distance(const Vec3& p) const {
    const double to_centre = (p - centre).norm();
    if (!x) return to_centre - radius;
    double d2 = INFINITY;
    for (int t = 0; t < kTargetBlock; ++t) {
      const double dx = x[t] - p.x(), dy = y[t] - p.y(), dz = z[t] - p.z();
      d2 = std::min(d2, dx * dx + dy * dy + dz * dz);
    }
    return std::sqrt(d2);
  }
};

/// Distance (in units of the core radius) from the pieces of a cut segment beyond which a target
/// may take them as singular, for a relative error at most `tolerance`: rc/(2√tolerance) (0 for
/// the singular law). The core factor of a segment's law depends on the target's distance h from
/// its LINE. A target at h ≲ rc from a long segment sums the segment's near pieces exactly, with
/// the core, but the far pieces of the same line by the singular multipole, which misses the core
/// factor K(h) on them: their singular velocity beyond a distance D along the line is
/// Γh/(8πD²), against the segment's own 2K(h)Γ/(4πh), a relative error of at most rc²/(4D²)
/// (K = h²/rc² as h → 0 for every core model). Measured on the long-wake case's step-900 wake at
/// tolerance 1e-6 with segment_split = 1 and the core rule alone (D = 62 rc): maximum relative
/// error 6.4e-5 (the bound gives 6.5e-5), relative L2 1.9e-6; without cutting 2.7e-8.
double cut_core_factor(const SegmentKernel& kernel, double tolerance);
/// The distance within which a target sums cut pieces exactly: cut_core_factor() times the
/// largest core radius of `segments`. The fast evaluators cut no segment into pieces shorter than
/// this (source_tree()'s min_length): at tolerance 1e-6 it is 500 rc, and on the long-wake case's
/// last wake the cut pieces made the FMM 7× slower than direct summation.
double cut_core_reach(const SegmentKernel& kernel, double tolerance, const Segments& segments);

/// With the block's targets known, the core rule takes the nearest target's distance, which lets
/// more cells with cores near the block pass than the ball's distance did; its reach is widened
/// by this margin so that the measured core error stays where it was (tests/fmm_test.cpp's random
/// cloud at tolerance 1e-6, every accepted cell a multipole: 1.3e-6 relative L2 with margin 1,
/// 4.5e-7 with 1.5, 2.4e-7 with 2; the long wake's cores are too small for it to matter).
inline constexpr double kNearestTargetCoreMargin = 1.5;

/// The multipole acceptance criterion for a target sphere against a cell.
struct Acceptance {
  double theta = 0.5;
  double core_factor = 0;
  /// Accepted cells with fewer segments are summed exactly instead (cheaper than the multipole).
  int min_far_size = 0;
  /// cut_core_factor(): the core rule for the cell's pieces of cut segments (OctreeCell::rc_cut).
  double cut_factor = 0;

  /// The distance from a cell's segments beyond which a target may take them as singular.
  double core_reach(const OctreeCell& c) const { return std::max(core_factor * c.rc_max, cut_factor * c.rc_cut); }

  /// Accepted when, with d the distance from the cell's centre to the nearest target (or to the
  /// ball), r_cell < θ·d and d − r_cell > core_reach(cell) (times kNearestTargetCoreMargin with
  /// the targets known): every target then sees the cell at a ratio r_cell / |x − centre| below θ,
  /// which bounds its truncation error, and stays clear of its cores. With the targets known, the
  /// ball's bounds decide first and the exact distance only between them.
  bool far(const OctreeCell& c, const TargetSphere& s) const {
    const double reach = core_reach(c) * (s.x ? kNearestTargetCoreMargin : 1.0);
    auto separated = [&](double d) { return d > 0 && c.radius < theta * d && d - c.radius > reach; };
    const double to_centre = (c.centre - s.centre).norm();
    if (separated(to_centre - s.radius)) return true;  // the ball's lower bound suffices
    return s.x && separated(to_centre + s.radius) && separated(s.distance(c.centre));
  }
};

/// The acceptance of either fast evaluator's resolved parameters (TreecodeParameters or
/// FmmParameters: theta, core_epsilon, min_far_size, tolerance) for `kernel`.
template <class Parameters>
Acceptance make_acceptance(const SegmentKernel& kernel, const Parameters& p) {
  return Acceptance{p.theta, core_distance_factor(kernel, p.core_epsilon), p.min_far_size,
                    cut_core_factor(kernel, p.tolerance)};
}

/// Depth-first walk of `tree` for the targets in `s`: calls visitor.far(cell) for accepted cells
/// of at least mac.min_far_size segments, visitor.near(cell) for smaller accepted cells and for
/// leaves that are not accepted (a cell's segments are contiguous, so near works on any cell);
/// every segment is covered exactly once. `stack`
/// is scratch (reserve stack_capacity(tree) to keep the walk allocation-free).
/// `root` is the cell to start from (the whole tree by default; the FMM starts at subtrees).
template <class Visitor>
void traverse(const Octree& tree, const TargetSphere& s, const Acceptance& mac, std::vector<int>& stack,
              Visitor& visitor, int root = 0) {
  if (tree.empty()) return;
  stack.clear();
  stack.push_back(root);
  while (!stack.empty()) {
    const int ci = stack.back();
    stack.pop_back();
    const OctreeCell& c = tree.cell(ci);
    if (mac.far(c, s)) {
      if (c.size() >= mac.min_far_size)
        visitor.far(ci);
      else
        visitor.near(ci);
    } else if (c.is_leaf()) {
      visitor.near(ci);
    } else {
      for (int k = c.child_count - 1; k >= 0; --k) stack.push_back(c.first_child + k);  // visit in order
    }
  }
}

/// The physics visitor of traverse(): far cells through their curl-form multipole (curl + slot[cell]
/// · curl_size), near cells through the shared P2P kernel, for one block of targets. Near cells are
/// gathered (in visit order, up to kNearBatch at a time) and summed by one P2P call each batch, so
/// the block's targets and sums stay in registers across cells; flush() after the last walk.
/// With `sphere` set, a far cell's expansion is truncated to the order its separation needs: the
/// error of order p' at ratio ρ = r_cell / d (d from the cell centre to the nearest point of the
/// sphere) goes as ρ^(p'+1), so p' = ⌈((p + 1)·ln θ + ln m) / ln ρ⌉ − 1 keeps every cell within
/// m·θ^(p+1), a margin m = 1/10 below the bound of the least separated accepted cell (measured:
/// m = 1 triples the relative L2 error on coaxial rings, since many cells add up).
struct VelocityVisitor {
  static constexpr int kNearBatch = 64;

  const Octree& tree;
  const SegmentExpansion& expansion;
  const SegmentKernel& kernel;
  const double* curl;
  const int* slot;
  const double *tx, *ty, *tz;
  double* scratch;  ///< expansion.evaluate_scratch_size()
  double *u, *v, *w;
  long far_evaluations = 0, near_pairs = 0;
  long far_terms = 0;  ///< Σ harmonic_term_count(p' + 1) over the far evaluations (their cost)
  const TargetSphere* sphere = nullptr;
  /// With sphere: a far cell at ρ = r_cell / (distance − sphere radius) < 1 is evaluated to the
  /// smallest order p' with ρ^(p'+1) ≤ far_bound, where far_bound = θ^(p+1)/10 (set_theta()): the
  /// truncation bound of the full order at the acceptance limit, with a margin of 10.
  double far_bound = 0;
  static double far_bound_for(double theta, int order) { return 0.1 * std::pow(theta, order + 1); }
  void set_theta(double theta) { far_bound = far_bound_for(theta, expansion.order()); }
  int near_count = 0;    ///< gathered near ranges not yet summed
  int near_begin[kNearBatch] = {}, near_end[kNearBatch] = {};
  /// The kernel's quantities of the tree's segments (P2pSources), or null: the kernel makes them.
  const P2pSources* prepared = nullptr;

  void far(int ci) {
    const OctreeCell& c = tree.cell(ci);
    int order = expansion.order();
    if (sphere) {
      const double rho = c.radius / ((c.centre - sphere->centre).norm() - sphere->radius);
      if (rho > 0 && rho < 1) {
        double power = rho * rho;  // ρ^(q+1)
        int q = 1;
        while (q < order && power > far_bound) {
          power *= rho;
          ++q;
        }
        order = q;
      }
    }
    expansion.evaluate(curl + static_cast<size_t>(slot[ci]) * static_cast<size_t>(expansion.curl_size()), c.centre,
                       tx, ty, tz, scratch, u, v, w, order);
    ++far_evaluations;
    far_terms += harmonic_term_count(order + 1);
  }
  void near(int ci) {
    const OctreeCell& c = tree.cell(ci);
    near_range(c.begin, c.end);
  }
  /// Segments [begin, end) of the tree's order, summed directly (at the next flush). A range that
  /// starts where the last gathered one ends extends it: the traversal visits sibling cells in tree
  /// order, so most near cells continue the previous one (92 % of them on rotor wakes), and one
  /// long range saves the kernel's per-range set-up (measured: 2–3 % of the FMM's time on the rotor
  /// wake at 2·10⁵ segments, tolerance 1e-6). The P2P sums are bit for bit those of separate ranges
  /// (same sources, same order); with fewer flushes, far cells' M2P terms are added at other points
  /// of the sum (rounding).
  void near_range(int begin, int end) {
    near_pairs += static_cast<long>(end - begin) * kTargetBlock;
    if (near_count > 0 && near_end[near_count - 1] == begin) {
      near_end[near_count - 1] = end;
      return;
    }
    if (near_count == kNearBatch) flush();
    near_begin[near_count] = begin;
    near_end[near_count] = end;
    ++near_count;
  }
  /// Sums the gathered near ranges into u, v, w.
  void flush() {
    if (near_count == 0) return;
    p2p_block(kernel, SegmentRanges{&tree.segments(), near_begin, near_end, near_count, prepared}, tx, ty, tz, u, v,
              w);
    near_count = 0;
  }
};

/// Largest stack depth of traverse() on this tree.
inline size_t stack_capacity(const Octree& tree) { return 8 * static_cast<size_t>(tree.levels() + 1) + 8; }

/// Targets in Morton order, grouped in blocks of kTargetBlock: block b holds order[kTargetBlock·b …]
/// (the last block padded with its last target) and spheres[b] bounds it.
struct TargetBlocks {
  std::vector<int> order;
  std::vector<TargetSphere> spheres;
  long blocks() const { return static_cast<long>(spheres.size()); }
  /// Original index of lane t of block b (padding repeats the last target).
  int target(long b, int t) const {
    const long i = std::min<long>(b * kTargetBlock + t, static_cast<long>(order.size()) - 1);
    return order[static_cast<size_t>(i)];
  }
};
TargetBlocks make_target_blocks(const Points& targets);

/// What the last induced_velocity call did.
struct TreecodeStats {
  double build_s = 0, upward_s = 0, traversal_s = 0;
  long cells = 0, leaves = 0, levels = 0;
  long far_evaluations = 0;  ///< (cell, target block) multipole evaluations
  long near_pairs = 0;       ///< (segment, target lane) exact evaluations, padding included
  long far_terms = 0;        ///< Σ harmonic_term_count(p' + 1) over the far evaluations
  long shifts = 0;           ///< M2M operations
  long split_pieces = 0;     ///< pieces added by cutting long segments (source_tree())
  /// The operation count in units of one exact (segment, target lane) interaction, weighted as the
  /// FMM's (FmmStats::work, FmmCosts in fmm/fmm.hpp): near pairs, M2P terms, P2M terms, M2M shifts.
  double work = 0;
};

class TreecodeEvaluator final : public VelocityEvaluator {
 public:
  /// kernel: used for the near field; the far field is the singular law (see the file comment).
  explicit TreecodeEvaluator(SegmentKernel kernel = {}, const TreecodeOptions& options = {});
  std::string_view name() const override { return "treecode"; }
  void induced_velocity(const Segments& segments, const Points& targets, Points& out) override;

  const SegmentKernel& kernel() const { return kernel_; }
  const TreecodeParameters& parameters() const { return params_; }
  const TreecodeStats& last_stats() const { return stats_; }

 private:
  SegmentKernel kernel_;
  TreecodeParameters params_;
  SegmentExpansion expansion_;
  TreecodeStats stats_;
  // Reused between calls: per cell its moment slot (−1: never a multipole), per slot the moments
  // and the curl form.
  std::vector<int> slot_;
  std::vector<double> moments_, curl_;
};

}  // namespace fastwake
