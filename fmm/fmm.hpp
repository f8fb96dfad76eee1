#pragma once
// Fast multipole method for the velocity of straight vortex segments (docs/theory.md, "Fast evaluators").
//
// Two octrees: sources over the segment midpoints (cells cover their segments, fmm/octree.hpp) and
// targets over the target points. Source cells carry the multipole moments of the treecode
// (fmm/expansion.hpp: P2M at the leaves, M2M upwards, folded into the curl form); target cells
// carry local expansions of the velocity (M2L, then L2L downwards, L2P at the leaves).
//
// Dual-tree traversal from (root, root). A pair (target cell T, source cell S) with centre distance
// R is accepted for the far field when
//   r_T + r_S < θ R   and   R − r_T − r_S > Acceptance::core_reach(S) (core_factor · rc_max(S), and
//   the reach of S's cut pieces, fmm/treecode.hpp),
// the second the treecode's core rule (fmm/treecode.hpp): R − r_T − r_S bounds the distance from any
// target of T to any segment of S. Then:
//   T a leaf of at most two target blocks → leaf list (below);
//   S smaller than min_far_size segments → near list (P2P for every target of T; no multipole);
//   otherwise                             → M2L.
// A pair that is not accepted goes to the leaf list when T is a leaf, and otherwise splits the cell
// with the larger radius (a source leaf never splits).
// Leaf list (T leaf, S): each block of kTargetBlock targets of T runs the treecode walk of S's
// subtree (fmm/treecode.hpp traverse(): M2P for cells accepted by the block's own targets, P2P
// for the rest), so the near field at the finest level is the treecode's, not the coarser one a
// leaf sphere would give (measured with 32-target leaves: 2.5× fewer near pairs on the rotor wake).
// Every (target, segment) pair is covered exactly once.
//
// Evaluations with fewer than 100 + 0.75·term_count(p) targets are summed directly (exact, and
// cheaper than the multipoles' set-up).
//
// Determinism: the traversal is serial and each target cell's interaction lists keep its order;
// every phase runs OpenMP-parallel over cells that own their outputs, and every target sums its
// contributions in the same order for any thread count. Hot loops allocate nothing.
#include <memory>
#include <string>
#include <vector>

#include "fmm/evaluator.hpp"
#include "fmm/expansion.hpp"
#include "fmm/octree.hpp"
#include "fmm/treecode.hpp"

namespace fastwake {

/// The resolved FMM settings (TreecodeOptions carries the user's accuracy options for both fast
/// evaluators: tolerance, order, theta, leaf_size, core_fraction, min_far_size).
struct FmmParameters {
  int order = 0;
  double theta = 0;
  int leaf_size = 0;         ///< most segments per source leaf
  int target_leaf_size = 0;  ///< most targets per target leaf
  double core_epsilon = 0;
  double tolerance = 0;      ///< the requested tolerance (the cut pieces' core rule, cut_core_factor())
  int min_far_size = 0;      ///< smallest source cell taken as a multipole
  int split_factor = 16;     ///< source cells below split_factor · min_far_size segments are not split
  double segment_split = 0;  ///< TreecodeOptions::segment_split
};

/// Fills in order/θ/leaf sizes from the tolerance (measured: tests/fmm_test.cpp, docs/performance.md)
/// unless overridden. Throws std::invalid_argument when options.validate() fails.
FmmParameters fmm_parameters(const TreecodeOptions& options);

/// The interaction lists of one dual-tree traversal: pairs (target cell, source cell) grouped by
/// target cell in CSR form (list of target cell t: begin[t] … begin[t + 1]), in traversal order.
struct InteractionLists {
  std::vector<int> m2l_begin, m2l_source;
  std::vector<int> near_begin, near_source;
  std::vector<int> leaf_begin, leaf_source;  ///< target leaves only: roots of the per-block treecode walks
};

/// What the last induced_velocity call did (phase wall times and counts).
struct FmmStats {
  /// near_s: the near lists and the leaf lists' walks (their P2P and M2P together), and the P2P
  /// kernel's per-segment quantities, made anew for each apply() (they carry Γ).
  double build_s = 0, lists_s = 0, p2m_s = 0, m2m_s = 0, m2l_s = 0, l2l_s = 0, l2p_s = 0, near_s = 0;
  long source_cells = 0, target_cells = 0, levels = 0;
  long m2l = 0;         ///< M2L operations (source cell → target cell)
  long m2p = 0;         ///< (source cell, target block) multipole evaluations in the leaf walks
  long near_pairs = 0;  ///< (segment, target lane) exact evaluations, padding included
  long far_terms = 0;   ///< Σ harmonic_term_count(p' + 1) over the M2P evaluations
  long shifts = 0;      ///< M2M and L2L operations
  long split_pieces = 0;  ///< pieces added by cutting long segments (source_tree())
  bool summed_directly = false;  ///< few targets: the call summed directly (no trees)
  /// The operation count in units of one exact (segment, target lane) interaction, from the counts
  /// above and the operators' measured costs (fmm_work()); compare with direct summation's
  /// segments × targets. Deterministic: it depends on the geometry only.
  double work = 0;
  double total_s() const { return build_s + lists_s + p2m_s + m2m_s + m2l_s + l2l_s + l2p_s + near_s; }
};

/// Costs of the FMM's operations relative to one exact (segment, target lane) interaction of the
/// P2P kernel, measured with bench/operator_benchmark on 1 thread and the phase timings of
/// bench/evaluator_sweep:
///   M2P per target lane, expansion order p, truncated to p': m2p_call + m2p_term ·
///     harmonic_term_count(p' + 1) (fmm/treecode.hpp: 4 per call and 0.19 per term on the folded
///     curl form, AMD EPYC Zen 5, 14 Dec 2026; the full-set recurrence before it cost 0.16 per term
///     up to p = 8 and 0.30 from p = 10 over term_count(p' + 1) terms on the Xeon);
///   M2L per (j, m) pair of m2l_pair_count(p): 0.28 (Xeon: M2L/10, M2L/14 per source cell 0.285,
///     0.277; on the Zen 5 0.35–0.37, before and after the folding, which only removed pairs);
///   P2M per segment and moment term: 2.6 (Xeon: 2.6 µs per segment at p = 12, term_count 455; on
///     the Zen 5 with the P2M of 14 Dec 2026, BM_P2M: 1.4 at p = 3, 1.8 at p = 7, 2.2 at p = 10);
///   M2M / L2L per shift and moment term: 40 (34–40 µs per shift at p = 12).
struct FmmCosts {
  static constexpr double m2l_pair = 0.28, p2m_term = 2.6, shift_term = 40;
  static constexpr double m2p_term = kM2pCostPerTerm, m2p_call = kM2pCostPerCall;  // fmm/treecode.hpp
};

/// The work of one evaluation in units of one exact (segment, target lane) interaction, from its
/// counts weighted by FmmCosts: near pairs, the M2Ps and Σ harmonic_term_count(p' + 1) over them, M2L operations,
/// M2M/L2L shifts, and the P2M of `segments` segments at `order`. The treecode counts its own with
/// m2l = 0 (TreecodeStats::work).
double evaluator_work(long near_pairs, long m2p, long far_terms, long m2l, long shifts, int order, long segments);
/// M2M (or L2L) shifts of a tree whose cells carry an expansion where slot[cell] ≥ 0: the cells
/// with an expansion whose parent has one.
long shift_count(const std::vector<OctreeCell>& cells, const std::vector<int>& slot);
/// The work of one FMM evaluation (FmmStats::work) from its counts.
double fmm_work(const FmmStats& stats, int order, long segments);

/// The traversal on its own (for tests and the evaluator): fills `lists` for the trees.
void build_interaction_lists(const Octree& targets, const Octree& sources, const FmmParameters& params,
                             const SegmentKernel& kernel, InteractionLists& lists);

class FmmEvaluator;

/// The FMM's plan of one geometry: the source tree (its segments in tree order, long ones cut),
/// the target tree, the interaction lists and which cells carry expansions. apply() runs the
/// passes that depend on the circulations: P2M, M2M, M2L, L2L, L2P and the near field. Few
/// targets: the plan sums directly (FmmStats::summed_directly).
class FmmPlan final : public EvaluationPlan {
 public:
  /// Plans for `evaluator`'s kernel and parameters (it must outlive the plan).
  explicit FmmPlan(const FmmEvaluator& evaluator) : eval_(evaluator) {}
  /// (Re)builds the plan for this geometry, reusing the plan's memory. With a share (TargetShare),
  /// apply() sums the near field and L2P of the part's target leaves only (contiguous runs of
  /// leaves of about equal estimated cost), then the parts' velocities and counts.
  void build(const Segments& segments, const Points& targets, const TargetShare& share = {});
  void apply(const double* gamma, Points& out) override;
  /// Build times and counts of build(), phase times and counts of the last apply().
  const FmmStats& stats() const { return stats_; }
  /// Frees what only this geometry needs (trees, the segments in tree order, their kernel
  /// quantities), keeping the expansions' buffers for the next build(). apply() then needs a new build().
  void release_geometry();

 private:
  void share_leaves();
  void upward_pass();
  void downward_pass();
  void near_field();

  const FmmEvaluator& eval_;
  FmmStats stats_;
  Eigen::Index num_targets_ = 0;
  bool direct_ = false;
  std::unique_ptr<EvaluationPlan> direct_plan_;  ///< few targets: direct summation's plan
  Octree sources_tree_, targets_tree_;
  std::vector<int> source_of_;  ///< per tree-order source segment: its index in the planned segments
  P2pSources prepared_;         ///< the P2P kernel's quantities of the tree's segments (per apply)
  InteractionLists lists_;
  std::vector<int> source_slot_, local_slot_, leaves_;
  TargetShare share_;
  std::vector<char> owned_;   ///< per entry of leaves_: this part sums it
  std::vector<char> needed_;  ///< per target cell: an owned leaf or an ancestor of one (its M2L, L2L)
  std::vector<double> moments_, curl_, local_;
  std::vector<double> su_, sv_, sw_;  // velocities in target-tree order
};

class FmmEvaluator final : public VelocityEvaluator {
 public:
  /// kernel: used for the near field; the far field is the singular law (as in the treecode).
  explicit FmmEvaluator(SegmentKernel kernel = {}, const TreecodeOptions& options = {});
  std::string_view name() const override { return "fmm"; }
  /// A plan made and applied once. The evaluator keeps the plan's expansion buffers for the next
  /// call and frees its trees, as a call did before plans (a long wake's tree in tree order, its
  /// pieces and their kernel quantities are ~100 MB at 10⁵ segments split into 8·10⁵ pieces).
  void induced_velocity(const Segments& segments, const Points& targets, Points& out) override;
  std::unique_ptr<EvaluationPlan> plan(const Segments& segments, const Points& targets) override;

  const SegmentKernel& kernel() const { return kernel_; }
  const FmmParameters& parameters() const { return params_; }
  const SegmentExpansion& expansion() const { return expansion_; }
  /// The statistics of the last induced_velocity() call.
  const FmmStats& last_stats() const { return last_.stats(); }

 private:
  SegmentKernel kernel_;
  FmmParameters params_;
  SegmentExpansion expansion_;
  FmmPlan last_{*this};
};

/// "auto": direct summation below `break_even` interactions (segments × targets) per evaluation
/// (by default auto_break_even_interactions(options.tolerance), fmm/evaluator.hpp); above, the
/// FMM, as long as its counted work (FmmStats::work) stays below kAutoWorkRatio × direct
/// summation's interactions. An FMM evaluation that counts more (a wake so tangled, or of segments
/// so long, that most pairs are near) sends the following evaluations to direct summation until
/// their interaction count has grown by the factor kAutoRetryGrowth, when the FMM is tried again.
/// The choice depends on the geometry only, never on timings, so a run repeats exactly.
inline constexpr double kAutoWorkRatio = 0.8;   // the work model runs ≈ 0.8–1.3× the measured time ratio (bench/README)
inline constexpr double kAutoRetryGrowth = 1.25;

class AutoEvaluator final : public VelocityEvaluator {
 public:
  /// break_even < 0: auto_break_even_interactions(options.tolerance).
  AutoEvaluator(SegmentKernel kernel, const TreecodeOptions& options, double break_even = -1)
      : direct_(kernel),
        fmm_(kernel, options),
        break_even_(break_even >= 0 ? break_even : auto_break_even_interactions(options.tolerance)) {}
  std::string_view name() const override { return "auto"; }
  void set_share(const TargetShare& share) override {
    share_ = share;
    direct_.set_share(share);
    fmm_.set_share(share);
  }
  void induced_velocity(const Segments& segments, const Points& targets, Points& out) override;
  /// Chooses per apply(), as induced_velocity() does per call, between a direct plan and an FMM
  /// plan of the same geometry (each made when first chosen).
  std::unique_ptr<EvaluationPlan> plan(const Segments& segments, const Points& targets) override;

  const AutoChoices* auto_choices() const override { return &choices_; }
  /// (retry_at, last choice, direct calls, FMM calls, fallbacks).
  std::vector<double> state() const override;
  void set_state(const std::vector<double>& s) override;
  /// The evaluator the last call used (Direct or Fmm), and the calls of each so far.
  EvaluatorKind last_choice() const { return last_; }
  long direct_calls() const { return choices_.direct; }
  long fmm_calls() const { return choices_.fmm; }
  /// Calls that found the FMM counting more work than direct summation.
  long fmm_fallbacks() const { return choices_.fallbacks; }
  const FmmEvaluator& fmm() const { return fmm_; }
  /// The interactions per evaluation from which the FMM is taken.
  double break_even() const { return break_even_; }
  /// Whether an evaluation of `pairs` (segment, target lane) interactions goes to the FMM.
  bool choose_fmm(double pairs);
  /// Records the FMM evaluation just made (its stats) of `pairs` interactions.
  void record_fmm(const FmmStats& stats, double pairs);

 private:
  DirectEvaluator direct_;
  FmmEvaluator fmm_;
  double break_even_;
  double retry_at_ = 0;  ///< after a fallback: interactions at which the FMM is tried again
  EvaluatorKind last_ = EvaluatorKind::Direct;
  AutoChoices choices_;
};

}  // namespace fastwake
