#pragma once
// The velocity-evaluator interface (fmm/README.md): velocities induced by a set of straight vortex
// segments at a set of target points. Implementations: direct summation (the reference), the
// treecode (fmm/treecode.hpp) and the FMM (fmm/fmm.hpp), and "auto", which picks direct summation
// or the FMM per evaluation.
#include <cmath>
#include <functional>
#include <initializer_list>
#include <memory>
#include <vector>
#include <stdexcept>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

#include "core/options.hpp"
#include "core/types.hpp"
#include "core/vortex.hpp"

namespace fastwake {

/// How often "auto" took each evaluator (AutoEvaluator, fmm/fmm.hpp).
struct AutoChoices {
  long direct = 0, fmm = 0;
  long fallbacks = 0;  ///< FMM calls that counted more work than direct summation
  AutoChoices& operator+=(const AutoChoices& o) {
    direct += o.direct;
    fmm += o.fmm;
    fallbacks += o.fallbacks;
    return *this;
  }
};

/// One process's share of an evaluation split over `parts` processes (the ranks of an MPI run,
/// docs/mpi.md). Every process holds the whole geometry and makes the same plan (trees, lists:
/// deterministic); each sums the velocities of the targets its part owns, leaving zeros elsewhere,
/// and sum_over_parts adds the parts' arrays element by element across the processes
/// (MPI_Allreduce), so every process ends with the whole result. A target's value is its owner's
/// sum plus zeros: the bits of the evaluation in one process. The counts a fast evaluator reports
/// (FmmStats: near pairs, M2Ps, work) are summed the same way, so "auto" makes the same choice in
/// every process. An evaluation with a share is collective: every process makes it, in the same
/// order. parts = 1 (the default): the whole evaluation, no sum.
struct TargetShare {
  int part = 0, parts = 1;
  /// Adds data[0 .. n) over the processes in place (every process gets the sum).
  std::function<void(double* data, size_t n)> sum_over_parts;
  bool whole() const { return parts <= 1; }
  /// The part's range [first, second) of `count` items split into `parts` contiguous ranges.
  std::pair<long, long> range(long count) const {
    if (whole()) return {0, count};
    return {count * part / parts, count * (part + 1) / parts};
  }
  void sum(double* data, size_t n) const {
    if (!whole() && n > 0) sum_over_parts(data, n);
  }
  /// Sums counts over the parts in place (as doubles: exact below 2⁵³).
  void sum_counts(std::initializer_list<long*> counts) const {
    if (whole()) return;
    std::vector<double> v;
    for (long* c : counts) v.push_back(static_cast<double>(*c));
    sum(v.data(), v.size());
    size_t k = 0;
    for (long* c : counts) *c = static_cast<long>(v[k++]);
  }
};

/// What an evaluator prepares from geometry alone, to be applied to many sets of circulations:
/// for the fast evaluators the source and target trees, the interaction lists and the near-field
/// ranges. Made by VelocityEvaluator::plan() from segments (end points and core radii; their Γ is
/// not used) and targets, it stays valid while neither moves, and while the evaluator that made
/// it lives. apply() gives bit for bit what induced_velocity() gives for the same segments with
/// those circulations.
class EvaluationPlan {
 public:
  virtual ~EvaluationPlan() = default;
  /// Writes to out (3×M) the velocity at the plan's targets induced by its segments with
  /// circulations gamma[i] (one per segment, in the order given to plan()).
  virtual void apply(const double* gamma, Points& out) = 0;
};

class VelocityEvaluator {
 public:
  virtual ~VelocityEvaluator() = default;
  virtual std::string_view name() const = 0;
  /// "auto"'s choices so far; null for the other evaluators.
  virtual const AutoChoices* auto_choices() const { return nullptr; }
  /// What an evaluator carries from one call to the next that changes its results ("auto"'s
  /// choice of the next evaluator), for a checkpoint; empty for the stateless ones.
  virtual std::vector<double> state() const { return {}; }
  /// Restores state(); throws std::invalid_argument for a state of the wrong size.
  virtual void set_state(const std::vector<double>& s) {
    if (!s.empty()) throw std::invalid_argument(std::string(name()) + ": this evaluator keeps no state");
  }
  /// Writes to out (resized to 3×M) the velocity at each target column induced by all segments.
  virtual void induced_velocity(const Segments& segments, const Points& targets, Points& out) = 0;
  /// The plan of this geometry. The default keeps a copy of it and evaluates afresh at each
  /// apply() (no reuse); direct summation, the FMM and "auto" plan for real.
  virtual std::unique_ptr<EvaluationPlan> plan(const Segments& segments, const Points& targets);
  /// Splits the following evaluations (and the plans made while it is set) over processes
  /// (TargetShare); TargetShare{} makes them whole again. Direct summation, the treecode, the FMM
  /// and "auto" split; results are the same bits as without a share.
  virtual void set_share(const TargetShare& share) { share_ = share; }
  const TargetShare& share() const { return share_; }

 protected:
  TargetShare share_;
};

/// Sets `evaluator`'s share for one scope (one distributed evaluation), then restores the one before.
class ShareScope {
 public:
  ShareScope(VelocityEvaluator& evaluator, const TargetShare& share) : e_(evaluator), before_(evaluator.share()) {
    e_.set_share(share);
  }
  ~ShareScope() { e_.set_share(before_); }
  ShareScope(const ShareScope&) = delete;
  ShareScope& operator=(const ShareScope&) = delete;

 private:
  VelocityEvaluator& e_;
  TargetShare before_;
};

/// Exact summation with the shared P2P kernel (fmm/p2p.hpp, the law of SegmentKernel): OpenMP over
/// target blocks, SIMD over a block's targets. Each target's sum runs over the sources in the same
/// order whatever the thread count, so the result is bit-identical for any number of threads (on
/// one machine: the AVX-512, AVX2 and portable instances differ in the last bits).
class DirectEvaluator final : public VelocityEvaluator {
 public:
  explicit DirectEvaluator(SegmentKernel kernel = {}) : kernel_(kernel) {}
  std::string_view name() const override { return "direct"; }
  void induced_velocity(const Segments& segments, const Points& targets, Points& out) override;
  /// Keeps the segments and the padded targets; apply() sums with the new circulations.
  std::unique_ptr<EvaluationPlan> plan(const Segments& segments, const Points& targets) override;
  /// The plan with an explicit share (instead of the evaluator's).
  std::unique_ptr<EvaluationPlan> plan(const Segments& segments, const Points& targets, const TargetShare& share) const;
  const SegmentKernel& kernel() const { return kernel_; }

 private:
  SegmentKernel kernel_;
};

struct TreecodeOptions;  // fmm/treecode.hpp

/// "auto" (AutoEvaluator, fmm/fmm.hpp): direct summation below this many interactions
/// (segments × targets) per evaluation; above, the FMM while it counts less work than direct.
/// The FMM's cost per interaction grows as the tolerance tightens, so the break-even does too.
/// Timed on the rotor-wake sweep, direct and FMM in the same run, 2 threads, AVX-512, two or three
/// runs (docs/performance.md, "Break-even of auto"): the FMM becomes faster than direct summation at
/// ≈ 6e5 interactions at tolerance 1e-2, 1.5e6 at 1e-3, 1e7 at 1e-4, 1.2e8 at 1e-6 and 1e9 at
/// 1e-9. 1.2e8 · (tolerance / 1e-6)^(−0.55) from 1e-6 up and 1.2e8 · (tolerance / 1e-6)^(−0.3)
/// below give 0.95–1.8× these, the larger factors on the side of direct summation (exact). Where
/// the P2P kernel is slower (AVX2) the FMM wins earlier, so there the rule errs towards direct.
inline double auto_break_even_interactions(double tolerance) {
  return 1.2e8 * std::pow(tolerance / 1e-6, tolerance >= 1e-6 ? -0.55 : -0.3);
}

/// The evaluator of `kind` with the shared kernel, from the registry of evaluators (one row per
/// EvaluatorKind in fmm/evaluator.cpp); `tree` holds the fast evaluators' accuracy options
/// (nullptr: defaults, relative tolerance 1e-6).
std::unique_ptr<VelocityEvaluator> make_evaluator(EvaluatorKind kind, const SegmentKernel& kernel,
                                                  const TreecodeOptions* tree = nullptr);

}  // namespace fastwake
