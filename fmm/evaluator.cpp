#include "fmm/evaluator.hpp"

#include <algorithm>
#include <array>
#include <stdexcept>
#include <vector>

#include "fmm/fmm.hpp"
#include "fmm/p2p.hpp"
#include "fmm/treecode.hpp"

namespace fastwake {

namespace {

constexpr int kBlock = kWideBlock;
// Sources per pass: the AVX-512 kernel reads 11 arrays of them (end points and the prepared
// quantities, P2pSources; the other instances also Γ/4π) × 8192 doubles = 704 KiB, inside a core's
// L2 (2 MiB on the Xeon machines, 1 MiB on Zen 5). Every thread runs its
// target blocks over one chunk of segments before the next, so a long wake streams from memory
// once per chunk and thread instead of once per target block (at 10⁶ segments the whole set is
// 64 MB).
constexpr size_t kSourceChunk = 8192;

}  // namespace

namespace {

// Targets padded to whole blocks of kBlock (the last target repeated): [x | y | z], lanes each.
std::vector<double> padded_targets(const Points& targets, size_t lanes) {
  const Eigen::Index m = targets.cols();
  std::vector<double> t(3 * lanes);
  for (size_t i = 0; i < lanes; ++i) {
    const Eigen::Index j = std::min<Eigen::Index>(static_cast<Eigen::Index>(i), m - 1);
    for (int d = 0; d < 3; ++d) t[d * lanes + i] = targets(d, j);
  }
  return t;
}

// Blocks of kBlock targets against the segments through the shared P2P block kernel (fmm/p2p.hpp),
// chunk after chunk of sources: every target sums its sources one by one in source order (the
// partial sums wait in memory between chunks, exactly), so the result is bit for bit that of one
// pass and does not depend on the thread count; it matches the scalar loop over SegmentKernel to a
// few ulp per pair. `t`: the padded targets of padded_targets(); `sources`: prepared for s.
// With a share, only the part's blocks are summed (the others stay zero) before the parts' sum.
void direct_sum(const SegmentKernel& kernel, const Segments& s, const P2pSources& sources, const std::vector<double>& t,
                Eigen::Index m, Points& out, const TargetShare& share) {
  out.resize(3, m);
  if (m == 0) return;
  const size_t lanes = t.size() / 3;
  const std::pair<long, long> part = share.range(static_cast<long>(lanes / kBlock));
  const long first_block = part.first, end_block = part.second;
  std::vector<double> acc(3 * lanes, 0.0);  // the running sums: [u | v | w], lanes each
  const size_t n = s.size();
#pragma omp parallel
  for (size_t c0 = 0; c0 < n; c0 += kSourceChunk) {
    const SegmentRange chunk = SegmentRange::of(s, c0, std::min(n, c0 + kSourceChunk), &sources);
#pragma omp for schedule(dynamic, 4)
    for (long blk = first_block; blk < end_block; ++blk) {
      const size_t i = static_cast<size_t>(blk) * kBlock;
      p2p_block_wide(kernel, chunk, &t[i], &t[lanes + i], &t[2 * lanes + i], &acc[i], &acc[lanes + i],
                     &acc[2 * lanes + i]);
    }
  }
  for (Eigen::Index j = 0; j < m; ++j)
    for (int d = 0; d < 3; ++d) out(d, j) = acc[static_cast<size_t>(d) * lanes + static_cast<size_t>(j)];
  share.sum(out.data(), static_cast<size_t>(out.size()));
}

size_t lanes_of(Eigen::Index m) { return static_cast<size_t>((m + kBlock - 1) / kBlock) * kBlock; }

class DirectPlan final : public EvaluationPlan {
 public:
  DirectPlan(const SegmentKernel& kernel, const Segments& s, const Points& targets, const TargetShare& share)
      : kernel_(kernel), segments_(s), m_(targets.cols()), t_(padded_targets(targets, lanes_of(targets.cols()))),
        share_(share) {}
  void apply(const double* gamma, Points& out) override {
    std::copy(gamma, gamma + segments_.size(), segments_.gamma.begin());
    sources_.prepare(kernel_, segments_);
    direct_sum(kernel_, segments_, sources_, t_, m_, out, share_);
  }

 private:
  SegmentKernel kernel_;
  Segments segments_;
  Eigen::Index m_;
  std::vector<double> t_;
  P2pSources sources_;
  TargetShare share_;
};

/// The default plan: the geometry kept, a fresh evaluation per apply(), with the share the
/// evaluator had when the plan was made (as the other plans keep theirs).
class GenericPlan final : public EvaluationPlan {
 public:
  GenericPlan(VelocityEvaluator& evaluator, const Segments& s, const Points& targets)
      : evaluator_(evaluator), segments_(s), targets_(targets), share_(evaluator.share()) {}
  void apply(const double* gamma, Points& out) override {
    std::copy(gamma, gamma + segments_.size(), segments_.gamma.begin());
    const ShareScope scope(evaluator_, share_);
    evaluator_.induced_velocity(segments_, targets_, out);
  }

 private:
  VelocityEvaluator& evaluator_;
  Segments segments_;
  Points targets_;
  TargetShare share_;
};

}  // namespace

std::unique_ptr<EvaluationPlan> VelocityEvaluator::plan(const Segments& segments, const Points& targets) {
  return std::make_unique<GenericPlan>(*this, segments, targets);
}

void DirectEvaluator::induced_velocity(const Segments& s, const Points& targets, Points& out) {
  if (targets.cols() == 0) {
    out.resize(3, 0);
    return;
  }
  P2pSources sources;  // the kernel's per-segment quantities, made once per call
  sources.prepare(kernel_, s);
  direct_sum(kernel_, s, sources, padded_targets(targets, lanes_of(targets.cols())), targets.cols(), out, share_);
}

std::unique_ptr<EvaluationPlan> DirectEvaluator::plan(const Segments& segments, const Points& targets) {
  return plan(segments, targets, share_);
}

std::unique_ptr<EvaluationPlan> DirectEvaluator::plan(const Segments& segments, const Points& targets,
                                                      const TargetShare& share) const {
  return std::make_unique<DirectPlan>(kernel_, segments, targets, share);
}

namespace {

using EvaluatorFactory = std::unique_ptr<VelocityEvaluator> (*)(const SegmentKernel&, const TreecodeOptions&);

// The registry: one row per EvaluatorKind (adding an evaluator: its class, one enumerator and name
// in core/options.hpp, one row here).
constexpr std::array<std::pair<EvaluatorKind, EvaluatorFactory>, 4> kEvaluators{{
    {EvaluatorKind::Direct,
     [](const SegmentKernel& k, const TreecodeOptions&) -> std::unique_ptr<VelocityEvaluator> {
       return std::make_unique<DirectEvaluator>(k);
     }},
    {EvaluatorKind::Treecode,
     [](const SegmentKernel& k, const TreecodeOptions& o) -> std::unique_ptr<VelocityEvaluator> {
       return std::make_unique<TreecodeEvaluator>(k, o);
     }},
    {EvaluatorKind::Fmm,
     [](const SegmentKernel& k, const TreecodeOptions& o) -> std::unique_ptr<VelocityEvaluator> {
       return std::make_unique<FmmEvaluator>(k, o);
     }},
    {EvaluatorKind::Auto,
     [](const SegmentKernel& k, const TreecodeOptions& o) -> std::unique_ptr<VelocityEvaluator> {
       return std::make_unique<AutoEvaluator>(k, o);
     }},
}};

}  // namespace

std::unique_ptr<VelocityEvaluator> make_evaluator(EvaluatorKind kind, const SegmentKernel& kernel,
                                                  const TreecodeOptions* tree) {
  for (const auto& [k, make] : kEvaluators)
    if (k == kind) return make(kernel, tree ? *tree : TreecodeOptions{});
  throw std::invalid_argument("make_evaluator: no evaluator registered for this kind");
}

}  // namespace fastwake
