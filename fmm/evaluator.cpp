#include "fmm/evaluator.hpp"

#include <algorithm>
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

// Blocks of kBlock targets against the segments through the shared P2P block kernel (fmm/p2p.hpp),
// chunk after chunk of sources: every target sums its sources one by one in source order (the
// partial sums wait in memory between chunks, exactly), so the result is bit for bit that of one
// pass and does not depend on the thread count; it matches the scalar loop over SegmentKernel to a
// few ulp per pair.
void DirectEvaluator::induced_velocity(const Segments& s, const Points& targets, Points& out) {
  out.resize(3, targets.cols());
  if (targets.cols() == 0) return;
  const Eigen::Index m = targets.cols();
  const Eigen::Index blocks = (m + kBlock - 1) / kBlock;
  const size_t lanes = static_cast<size_t>(blocks) * kBlock;
  // Targets padded with the last one, and the running sums: [x | y | z] and [u | v | w], lanes each.
  std::vector<double> t(3 * lanes), acc(3 * lanes, 0.0);
  for (size_t i = 0; i < lanes; ++i) {
    const Eigen::Index j = std::min<Eigen::Index>(static_cast<Eigen::Index>(i), m - 1);
    for (int d = 0; d < 3; ++d) t[d * lanes + i] = targets(d, j);
  }
  const size_t n = s.size();
  P2pSources sources;  // the kernel's per-segment quantities, made once per call
  sources.prepare(kernel_, s);
#pragma omp parallel
  for (size_t c0 = 0; c0 < n; c0 += kSourceChunk) {
    const SegmentRange chunk = SegmentRange::of(s, c0, std::min(n, c0 + kSourceChunk), &sources);
#pragma omp for schedule(dynamic, 4)
    for (Eigen::Index blk = 0; blk < blocks; ++blk) {
      const size_t i = static_cast<size_t>(blk) * kBlock;
      p2p_block_wide(kernel_, chunk, &t[i], &t[lanes + i], &t[2 * lanes + i], &acc[i], &acc[lanes + i],
                     &acc[2 * lanes + i]);
    }
  }
  for (Eigen::Index j = 0; j < m; ++j)
    for (int d = 0; d < 3; ++d) out(d, j) = acc[static_cast<size_t>(d) * lanes + static_cast<size_t>(j)];
}

std::unique_ptr<VelocityEvaluator> make_evaluator(EvaluatorKind kind, const SegmentKernel& kernel,
                                                  const TreecodeOptions* tree) {
  if (kind == EvaluatorKind::Auto) return std::make_unique<AutoEvaluator>(kernel, tree ? *tree : TreecodeOptions{});
  if (kind == EvaluatorKind::Direct) return std::make_unique<DirectEvaluator>(kernel);
  if (kind == EvaluatorKind::Treecode)
    return std::make_unique<TreecodeEvaluator>(kernel, tree ? *tree : TreecodeOptions{});
  return std::make_unique<FmmEvaluator>(kernel, tree ? *tree : TreecodeOptions{});
}

}  // namespace fastwake
