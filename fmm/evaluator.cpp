#include "fmm/evaluator.hpp"

#include <algorithm>
#include <stdexcept>

#include "fmm/fmm.hpp"
#include "fmm/p2p.hpp"
#include "fmm/treecode.hpp"

namespace fastwake {

std::string_view to_string(EvaluatorKind k) {
  switch (k) {
    case EvaluatorKind::Direct: return "direct";
    case EvaluatorKind::Treecode: return "treecode";
    case EvaluatorKind::Fmm: return "fmm";
    case EvaluatorKind::Auto: return "auto";
  }
  return "?";
}

std::optional<EvaluatorKind> evaluator_kind_from_string(std::string_view s) {
  if (s == "direct") return EvaluatorKind::Direct;
  if (s == "treecode") return EvaluatorKind::Treecode;
  if (s == "fmm") return EvaluatorKind::Fmm;
  if (s == "auto") return EvaluatorKind::Auto;
  return std::nullopt;
}

namespace {

constexpr int kBlock = kTargetBlock;

}  // namespace

// Blocks of kBlock targets against all segments through the shared P2P block kernel (fmm/p2p.hpp):
// every target sums its sources one by one in source order, so the result does not depend on the
// thread count (bit for bit); it matches the scalar loop over SegmentKernel to a few ulp per pair.
void DirectEvaluator::induced_velocity(const Segments& s, const Points& targets, Points& out) {
  out.resize(3, targets.cols());
  if (targets.cols() == 0) return;
  const Eigen::Index m = targets.cols();
  const Eigen::Index blocks = (m + kBlock - 1) / kBlock;
  const SegmentRange all = SegmentRange::of(s, 0, s.size());
#pragma omp parallel for schedule(static)
  for (Eigen::Index blk = 0; blk < blocks; ++blk) {
    alignas(64) double tx[kBlock], ty[kBlock], tz[kBlock], u[kBlock] = {}, v[kBlock] = {}, w[kBlock] = {};
    const Eigen::Index t0 = blk * kBlock;
    for (int t = 0; t < kBlock; ++t) {
      const Eigen::Index i = std::min<Eigen::Index>(t0 + t, m - 1);  // pad with the last target
      tx[t] = targets(0, i);
      ty[t] = targets(1, i);
      tz[t] = targets(2, i);
    }
    p2p_block(kernel_, all, tx, ty, tz, u, v, w);
    for (int t = 0; t < kBlock && t0 + t < m; ++t) {
      out(0, t0 + t) = u[t];
      out(1, t0 + t) = v[t];
      out(2, t0 + t) = w[t];
    }
  }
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
