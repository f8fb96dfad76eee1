#include "fmm/treecode.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "fmm/fmm.hpp"  // evaluator_work() and shift_count(): the work count

namespace fastwake {

std::string TreecodeOptions::validate() const {
  if (!(tolerance > 0 && tolerance < 1)) return "tolerance must be in (0, 1), got " + std::to_string(tolerance);
  if (order > SegmentExpansion::kMaxOrder)
    return "order must be at most " + std::to_string(SegmentExpansion::kMaxOrder) + ", got " + std::to_string(order);
  if (theta != 0 && !(theta > 0 && theta < 1)) return "theta must be in (0, 1), got " + std::to_string(theta);
  if (!(core_fraction > 0 && core_fraction <= 1))
    return "core_fraction must be in (0, 1], got " + std::to_string(core_fraction);
  if (leaf_size < 0) return "leaf_size must be non-negative, got " + std::to_string(leaf_size);
  if (!(segment_split == 0 || segment_split >= 0.5))
    return "segment_split must be 0 (off) or at least 0.5, got " + std::to_string(segment_split);
  return {};
}

TreecodeParameters treecode_parameters(const TreecodeOptions& o) {
  if (const std::string why = o.validate(); !why.empty()) throw std::invalid_argument("treecode: " + why);
  TreecodeParameters p;
  // The core criterion's ε, a fraction of the tolerance: segments whose LINE passes within a few rc
  // of the target keep an O(rc/d)³ core error beyond the criterion's distance. Measured relative L2
  // core error (singular far field accurate to 1e-8): ε = tol gives 1–2.5·tol on helical wakes;
  // ε = tol/10 gives 0.04·tol on helices but 1.2·tol on a dense random cloud with rc ≤ L/20.
  p.core_epsilon = o.core_fraction * o.tolerance;
  p.tolerance = o.tolerance;
  // Measured on random clouds, helical wakes and coaxial rings with the singular law (tests/
  // treecode_test.cpp, bench/evaluator_sweep): relative L2 error ≈ C·θ^(p+1) with C ≈ 0.005–0.02.
  // θ shrinks with the tolerance (fewer, cheaper terms beat a wider near field at high accuracy);
  // p is the smallest order with 0.01·θ^(p+1) ≤ tol/2. This gives p = 4 at 1e-3 (θ = 0.5),
  // p = 10 at 1e-6 (θ = 0.4), p = 13 at 1e-9 (θ = 0.3).
  const double tol = o.tolerance;
  p.theta = o.theta > 0 ? o.theta : (tol >= 1e-4 ? 0.5 : (tol >= 1e-7 ? 0.4 : 0.3));
  const double need = std::log(tol / (2 * 0.01)) / std::log(p.theta);  // ≥ p + 1
  p.order = o.order >= 0 ? o.order : std::clamp(static_cast<int>(std::ceil(need - 1e-9)) - 1, kLowestOrder, 30);
  p.leaf_size = o.leaf_size > 0 ? o.leaf_size : 48;
  p.segment_split = o.segment_split;
  p.min_far_size = o.min_far_size >= 0 ? o.min_far_size : default_min_far_size(p.order);  // the cost balance
  return p;
}

double core_distance_factor(const SegmentKernel& k, double eps) {
  switch (k.model) {
    case CoreModel::Singular: return 0;
    case CoreModel::Rankine:
    case CoreModel::CutOff: return 1;
    case CoreModel::Vatistas: {
      const double n = k.vatistas_n;
      return std::pow(n * eps, -1.0 / (2.0 * n));
    }
  }
  return 0;
}

double cut_core_factor(const SegmentKernel& k, double tolerance) {
  return k.model == CoreModel::Singular ? 0.0 : 0.5 / std::sqrt(tolerance);
}

double cut_core_reach(const SegmentKernel& k, double tolerance, const Segments& segments) {
  const double factor = cut_core_factor(k, tolerance);
  if (factor == 0) return 0;
  double rc = 0;
  for (double r : segments.rc) rc = std::max(rc, std::abs(r));
  return factor * rc;
}

TargetBlocks make_target_blocks(const Points& targets) {
  TargetBlocks tb;
  tb.order = morton_order(targets);
  const long m = static_cast<long>(targets.cols());
  const long nb = (m + kTargetBlock - 1) / kTargetBlock;
  tb.spheres.resize(static_cast<size_t>(nb));
  for (long b = 0; b < nb; ++b) {
    Vec3 lo = Vec3::Constant(INFINITY), hi = Vec3::Constant(-INFINITY);
    for (int t = 0; t < kTargetBlock; ++t) {
      const Vec3 x = targets.col(tb.target(b, t));
      lo = lo.cwiseMin(x);
      hi = hi.cwiseMax(x);
    }
    TargetSphere& s = tb.spheres[static_cast<size_t>(b)];
    s.centre = 0.5 * (lo + hi);
    double r2 = 0;
    for (int t = 0; t < kTargetBlock; ++t) r2 = std::max(r2, (targets.col(tb.target(b, t)) - s.centre).squaredNorm());
    s.radius = std::sqrt(r2);
  }
  return tb;
}

TreecodeEvaluator::TreecodeEvaluator(SegmentKernel kernel, const TreecodeOptions& options)
    : kernel_(kernel), params_(treecode_parameters(options)), expansion_(params_.order) {}

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

}  // namespace

void TreecodeEvaluator::induced_velocity(const Segments& segments, const Points& targets, Points& out) {
  stats_ = {};
  out.setZero(3, targets.cols());
  if (targets.cols() == 0 || segments.size() == 0) return;

  // Tree.
  auto t0 = Clock::now();
  const Octree tree = source_tree(segments, params_.leaf_size, params_.segment_split, &stats_.split_pieces, nullptr,
                                  cut_core_reach(kernel_, params_.tolerance, segments));
  const TargetBlocks blocks = make_target_blocks(targets);
  P2pSources sources;  // the P2P kernel's quantities of the tree's segments
  sources.prepare(kernel_, tree.segments());
  stats_.build_s = seconds_since(t0);
  const auto& cells = tree.cells();
  stats_.cells = static_cast<long>(cells.size());
  stats_.levels = tree.levels();
  for (const auto& c : cells) stats_.leaves += c.is_leaf() ? 1 : 0;

  // Upward pass. Only cells of at least min_far_size segments are ever evaluated as multipoles, so
  // only they get moments (slot_[cell] ≥ 0): from their children's moments by M2M where a child has
  // them, by P2M over the child's contiguous segment range where it has not (leaves: P2M over all).
  // Level by level from the deepest, each level in parallel; then the curl form.
  t0 = Clock::now();
  const auto ms = static_cast<size_t>(expansion_.moment_size()), cs = static_cast<size_t>(expansion_.curl_size());
  slot_.assign(cells.size(), -1);
  int slots = 0;
  for (size_t ci = 0; ci < cells.size(); ++ci)
    if (cells[ci].size() >= std::max(1, params_.min_far_size)) slot_[ci] = slots++;
  moments_.resize(static_cast<size_t>(slots) * ms);  // each cell zeroes its own below, in parallel
  curl_.resize(static_cast<size_t>(slots) * cs);
  for (int l = tree.levels() - 1; l >= 0; --l) {
    const int begin = tree.level_begin(l), end = tree.level_begin(l + 1);
#pragma omp parallel
    {
      std::vector<double> scratch(static_cast<size_t>(expansion_.moment_scratch_size()));
#pragma omp for schedule(dynamic, 4)
      for (int ci = begin; ci < end; ++ci) {
        const int slot = slot_[static_cast<size_t>(ci)];
        if (slot < 0) continue;
        const OctreeCell& c = cells[static_cast<size_t>(ci)];
        double* M = moments_.data() + static_cast<size_t>(slot) * ms;
        std::fill(M, M + ms, 0.0);
        if (c.is_leaf()) {
          expansion_.p2m(SegmentRange::of(tree.segments(), static_cast<size_t>(c.begin), static_cast<size_t>(c.end)),
                         c.centre, M, scratch.data());
        } else {
          for (int k = 0; k < c.child_count; ++k) {
            const int ch = c.first_child + k;
            const OctreeCell& child = cells[static_cast<size_t>(ch)];
            const int cslot = slot_[static_cast<size_t>(ch)];
            if (cslot >= 0)
              expansion_.m2m(moments_.data() + static_cast<size_t>(cslot) * ms, child.centre, c.centre, M,
                             scratch.data());
            else
              expansion_.p2m(SegmentRange::of(tree.segments(), static_cast<size_t>(child.begin),
                                              static_cast<size_t>(child.end)),
                             c.centre, M, scratch.data());
          }
        }
        expansion_.curl_form(M, curl_.data() + static_cast<size_t>(slot) * cs, scratch.data());
      }
    }
  }
  stats_.upward_s = seconds_since(t0);

  // Traversal, one target block at a time.
  t0 = Clock::now();
  const Acceptance mac = make_acceptance(kernel_, params_);
  long far_evaluations = 0, near_pairs = 0, far_terms = 0;
  const long m = static_cast<long>(targets.cols());
  const std::pair<long, long> part = share_.range(blocks.blocks());  // a share: its run of blocks
  const long first_block = part.first, end_block = part.second;
#pragma omp parallel reduction(+ : far_evaluations, near_pairs, far_terms)
  {
    std::vector<double> scratch(static_cast<size_t>(expansion_.evaluate_scratch_size()));
    std::vector<int> stack;
    stack.reserve(stack_capacity(tree));
    alignas(64) double tx[kTargetBlock], ty[kTargetBlock], tz[kTargetBlock];
    alignas(64) double u[kTargetBlock], v[kTargetBlock], w[kTargetBlock];
    VelocityVisitor vis{tree, expansion_, kernel_, curl_.data(), slot_.data(), tx, ty, tz, scratch.data(), u, v, w};
    vis.prepared = &sources;
    vis.set_theta(params_.theta);
#pragma omp for schedule(dynamic, 4)
    for (long b = first_block; b < end_block; ++b) {
      for (int t = 0; t < kTargetBlock; ++t) {
        const int i = blocks.target(b, t);
        tx[t] = targets(0, i);
        ty[t] = targets(1, i);
        tz[t] = targets(2, i);
        u[t] = v[t] = w[t] = 0;
      }
      TargetSphere sphere = blocks.spheres[static_cast<size_t>(b)];
      sphere.x = tx;
      sphere.y = ty;
      sphere.z = tz;
      vis.sphere = &sphere;
      traverse(tree, sphere, mac, stack, vis);
      vis.flush();
      for (int t = 0; t < kTargetBlock && b * kTargetBlock + t < m; ++t) {
        const int i = blocks.target(b, t);
        out(0, i) = u[t];
        out(1, i) = v[t];
        out(2, i) = w[t];
      }
    }
    far_evaluations += vis.far_evaluations;
    near_pairs += vis.near_pairs;
    far_terms += vis.far_terms;
  }
  if (!share_.whole()) {
    share_.sum(out.data(), static_cast<size_t>(out.size()));
    share_.sum_counts({&far_evaluations, &near_pairs, &far_terms});
  }
  stats_.far_evaluations = far_evaluations;
  stats_.near_pairs = near_pairs;
  stats_.far_terms = far_terms;
  stats_.traversal_s = seconds_since(t0);
  stats_.shifts = shift_count(cells, slot_);
  stats_.work = evaluator_work(near_pairs, far_evaluations, far_terms, 0, stats_.shifts, params_.order,
                               static_cast<long>(tree.segments().size()));
}

}  // namespace fastwake
