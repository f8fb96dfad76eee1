#include "fmm/fmm.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <utility>

#include "fmm/p2p.hpp"

namespace fastwake {

FmmParameters fmm_parameters(const TreecodeOptions& o) {
  if (const std::string why = o.validate(); !why.empty()) throw std::invalid_argument("fmm: " + why);
  FmmParameters p;
  p.core_epsilon = o.core_fraction * o.tolerance;
  p.tolerance = o.tolerance;
  // Measured (tests/fmm_test.cpp, docs/performance.md): relative L2 error ≈ C·θ^(p+1) with the pair
  // criterion (r_T + r_S)/R < θ; see fmm/README.md for the table behind these choices.
  const double tol = o.tolerance;
  // θ = 0.4 from 1e-4 to 1e-7 (was 0.45): with the cost balance below, 6–12 % less work on the
  // rotor wake at 2e4…3e5 segments and on rings, +6 % on a 1e5 random cloud (work-count scan,
  // the git history of bench/README.md); 0.35 and 0.45 were worse there, and ≥ 1e-4 θ = 0.5 stays the best of
  // 0.45…0.55. Below 1e-7, θ = 0.35 (p = 16 at 1e-9): 6–8 % less work than 0.4 on the rotor wake.
  p.theta = o.theta > 0 ? o.theta : (tol >= 1e-4 ? 0.5 : (tol >= 1e-7 ? 0.4 : 0.35));
  const double need = std::log(tol / (2 * 0.01)) / std::log(p.theta);  // ≥ p + 1
  p.order = o.order >= 0 ? o.order : std::clamp(static_cast<int>(std::ceil(need - 1e-9)) - 1, kLowestOrder, 30);
  p.leaf_size = o.leaf_size > 0 ? o.leaf_size : 48;
  // Measured by the work count (the git history of bench/README.md): 128 against 32 cuts it by 10–20 % on the rotor
  // wake at 2e4…3e5 segments and tolerances 1e-4 and 1e-6, and by 14 % on the free wake; 512 is
  // better at 1e-6 but worse at 1e-4.
  p.target_leaf_size = 128;
  p.segment_split = o.segment_split;
  p.min_far_size = o.min_far_size >= 0 ? o.min_far_size : default_min_far_size(p.order);  // the cost balance
  return p;
}

double evaluator_work(long near_pairs, long m2p, long far_terms, long m2l, long shifts, int order, long segments) {
  const double terms = term_count(order);
  return static_cast<double>(near_pairs) +
         kTargetBlock * (FmmCosts::m2p_call * static_cast<double>(m2p) +
                         FmmCosts::m2p_term * static_cast<double>(far_terms)) +
         FmmCosts::m2l_pair * static_cast<double>(m2l_pair_count(order)) * static_cast<double>(m2l) +
         FmmCosts::p2m_term * terms * static_cast<double>(segments) +
         FmmCosts::shift_term * terms * static_cast<double>(shifts);
}

long shift_count(const std::vector<OctreeCell>& cells, const std::vector<int>& slot) {
  long n = 0;
  for (size_t c = 0; c < cells.size(); ++c)
    n += slot[c] >= 0 && cells[c].parent >= 0 && slot[static_cast<size_t>(cells[c].parent)] >= 0;
  return n;
}

double fmm_work(const FmmStats& st, int order, long segments) {
  return evaluator_work(st.near_pairs, st.m2p, st.far_terms, st.m2l, st.shifts, order, segments);
}

void build_interaction_lists(const Octree& T, const Octree& S, const FmmParameters& prm, const SegmentKernel& kernel,
                             InteractionLists& lists) {
  const Acceptance mac = make_acceptance(kernel, prm);
  // A source cell this small is not split against a larger target cell: its children would be too
  // small for multipoles, so the target side is refined instead, down to the per-block walks.
  const int split_min = prm.split_factor * prm.min_far_size;
  std::vector<std::pair<int, int>> m2l, near, leaf, stack;
  if (!T.empty() && !S.empty()) stack.emplace_back(0, 0);
  while (!stack.empty()) {
    const auto [t, s] = stack.back();
    stack.pop_back();
    const OctreeCell& ct = T.cell(t);
    const OctreeCell& cs = S.cell(s);
    const double R = (ct.centre - cs.centre).norm();
    const double gap = R - ct.radius - cs.radius;  // ≤ the distance from any target of T to any segment of S
    const bool accepted = ct.radius + cs.radius < prm.theta * R && gap > mac.core_reach(cs);
    if (ct.is_leaf() && (!accepted || ct.size() <= 2 * kTargetBlock)) {
      leaf.emplace_back(t, s);
    } else if (accepted) {
      (cs.size() < prm.min_far_size ? near : m2l).emplace_back(t, s);
    } else if (cs.is_leaf() || ct.radius > cs.radius || cs.size() < split_min) {
      for (int k = ct.child_count - 1; k >= 0; --k) stack.emplace_back(ct.first_child + k, s);
    } else {
      for (int k = cs.child_count - 1; k >= 0; --k) stack.emplace_back(t, cs.first_child + k);
    }
  }
  // Stable counting sort by target cell: CSR lists in traversal order.
  const size_t nt = T.cells().size();
  auto to_csr = [nt](const std::vector<std::pair<int, int>>& pairs, std::vector<int>& begin, std::vector<int>& src) {
    begin.assign(nt + 1, 0);
    for (const auto& [t, s] : pairs) ++begin[static_cast<size_t>(t) + 1];
    for (size_t i = 0; i < nt; ++i) begin[i + 1] += begin[i];
    src.resize(pairs.size());
    std::vector<int> fill(begin.begin(), begin.end() - 1);
    for (const auto& [t, s] : pairs) src[static_cast<size_t>(fill[static_cast<size_t>(t)]++)] = s;
  };
  to_csr(m2l, lists.m2l_begin, lists.m2l_source);
  to_csr(near, lists.near_begin, lists.near_source);
  to_csr(leaf, lists.leaf_begin, lists.leaf_source);
}

FmmEvaluator::FmmEvaluator(SegmentKernel kernel, const TreecodeOptions& options)
    : kernel_(kernel), params_(fmm_parameters(options)), expansion_(params_.order) {}

namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Calls f(tx, ty, tz, u, v, w, i0, lanes) for each block of kTargetBlock targets of target cell c
// (tree order i0 … i0 + lanes − 1; the block padded with the cell's last target), with the block's
// coordinates loaded and u, v, w zeroed; f accumulates into u, v, w, which are then added to
// (su, sv, sw) for the block's real targets.
template <class F>
void for_target_blocks(const Octree& T, const OctreeCell& c, double* su, double* sv, double* sw, F&& f) {
  const Segments& pts = T.segments();
  for (int i0 = c.begin; i0 < c.end; i0 += kTargetBlock) {
    const int lanes = std::min(kTargetBlock, c.end - i0);
    alignas(64) double tx[kTargetBlock], ty[kTargetBlock], tz[kTargetBlock];
    alignas(64) double u[kTargetBlock] = {}, v[kTargetBlock] = {}, w[kTargetBlock] = {};
    for (int t = 0; t < kTargetBlock; ++t) {
      const auto i = static_cast<size_t>(i0 + std::min(t, lanes - 1));
      tx[t] = pts.ax[i];
      ty[t] = pts.ay[i];
      tz[t] = pts.az[i];
    }
    f(tx, ty, tz, u, v, w);
    for (int t = 0; t < lanes; ++t) {
      const auto i = static_cast<size_t>(i0 + t);
      su[i] += u[t];
      sv[i] += v[t];
      sw[i] += w[t];
    }
  }
}

}  // namespace

void FmmPlan::build(const Segments& segments, const Points& targets, const TargetShare& share) {
  const FmmParameters& prm = eval_.parameters();
  const SegmentExpansion& expansion = eval_.expansion();
  stats_ = {};
  share_ = share;
  num_targets_ = targets.cols();
  direct_ = false;
  direct_plan_.reset();
  if (targets.cols() == 0 || segments.size() == 0) {
    sources_tree_ = Octree();  // nothing to sum: apply() writes zeros
    return;
  }
  // Few targets (the control points or load points of a small lattice against a long wake): the
  // moments alone cost about 0.75·term_count(p) P2P interactions per segment (P2M: ⌈(p + 1)/2⌉
  // Gauss points × term_count(p) terms × 6 flops against ≈ 55 flops per interaction), plus the
  // trees, so summing directly is cheaper and exact.
  if (targets.cols() < 100 + 3 * term_count(prm.order) / 4) {
    direct_ = true;
    direct_plan_ = DirectEvaluator(eval_.kernel()).plan(segments, targets, share_);
    stats_.near_pairs = static_cast<long>(segments.size()) * static_cast<long>(targets.cols());
    stats_.work = static_cast<double>(stats_.near_pairs);
    stats_.summed_directly = true;
    return;
  }

  // Trees and lists; every tree-order segment (a piece of a cut one too) knows where its Γ comes from.
  auto t0 = Clock::now();
  build_source_tree(sources_tree_, segments, prm.leaf_size, prm.segment_split, &stats_.split_pieces, &source_of_,
                    cut_core_reach(eval_.kernel(), prm.tolerance, segments));
  targets_tree_ = Octree(targets, prm.target_leaf_size);
  const Octree& S = sources_tree_;
  const Octree& T = targets_tree_;
  stats_.build_s = seconds_since(t0);
  stats_.source_cells = static_cast<long>(S.cells().size());
  stats_.target_cells = static_cast<long>(T.cells().size());
  stats_.levels = std::max(S.levels(), T.levels());
  t0 = Clock::now();
  build_interaction_lists(T, S, prm, eval_.kernel(), lists_);
  stats_.lists_s = seconds_since(t0);
  const auto& scells = S.cells();
  const auto& tcells = T.cells();
  const int ns = static_cast<int>(scells.size()), nt = static_cast<int>(tcells.size());

  // Source moments: only cells of at least min_far_size segments are ever far (slot ≥ 0).
  source_slot_.assign(static_cast<size_t>(ns), -1);
  int slots = 0;
  for (int c = 0; c < ns; ++c)
    if (scells[static_cast<size_t>(c)].size() >= std::max(1, prm.min_far_size)) source_slot_[static_cast<size_t>(c)] = slots++;
  moments_.resize(static_cast<size_t>(slots) * static_cast<size_t>(expansion.moment_size()));
  curl_.resize(static_cast<size_t>(slots) * static_cast<size_t>(expansion.curl_size()));

  // Local expansions: a target cell has one when it or an ancestor receives an M2L.
  local_slot_.assign(static_cast<size_t>(nt), -1);
  int locals = 0;
  for (int t = 0; t < nt; ++t) {
    const OctreeCell& c = tcells[static_cast<size_t>(t)];
    const bool own = lists_.m2l_begin[static_cast<size_t>(t) + 1] > lists_.m2l_begin[static_cast<size_t>(t)];
    if (own || (c.parent >= 0 && local_slot_[static_cast<size_t>(c.parent)] >= 0)) local_slot_[static_cast<size_t>(t)] = locals++;
  }
  local_.resize(static_cast<size_t>(locals) * static_cast<size_t>(expansion.local_size()));
  // M2M: cells with moments whose parent has moments; L2L: the same for local expansions.
  stats_.shifts = shift_count(scells, source_slot_) + shift_count(tcells, local_slot_);
  leaves_.clear();
  for (int t = 0; t < nt; ++t)
    if (tcells[static_cast<size_t>(t)].is_leaf()) leaves_.push_back(t);
  share_leaves();
}

void FmmPlan::share_leaves() {
  owned_.assign(leaves_.size(), 1);
  needed_.assign(targets_tree_.cells().size(), 1);
  if (share_.whole()) return;
  // Each leaf's cost estimated from the plan alone: its targets times the segments of its and its
  // ancestors' near lists and of its walks' roots (an upper bound on what a walk sums). The parts
  // take contiguous runs of leaves along the Morton curve (the leaves by their first target in
  // tree order), cut where the running cost crosses k/parts of the total.
  const auto& tcells = targets_tree_.cells();
  const auto& scells = sources_tree_.cells();
  std::vector<double> cost(leaves_.size());
  double total = 0;
  for (size_t li = 0; li < leaves_.size(); ++li) {
    const int leaf = leaves_[li];
    double sources = 0;
    for (int a = leaf; a >= 0; a = tcells[static_cast<size_t>(a)].parent)
      for (int k = lists_.near_begin[static_cast<size_t>(a)]; k < lists_.near_begin[static_cast<size_t>(a) + 1]; ++k)
        sources += scells[static_cast<size_t>(lists_.near_source[static_cast<size_t>(k)])].size();
    for (int k = lists_.leaf_begin[static_cast<size_t>(leaf)]; k < lists_.leaf_begin[static_cast<size_t>(leaf) + 1]; ++k)
      sources += scells[static_cast<size_t>(lists_.leaf_source[static_cast<size_t>(k)])].size();
    cost[li] = (sources + 1) * tcells[static_cast<size_t>(leaf)].size();
    total += cost[li];
  }
  std::vector<size_t> along(leaves_.size());
  std::iota(along.begin(), along.end(), size_t{0});
  std::sort(along.begin(), along.end(), [&](size_t a, size_t b) {
    return tcells[static_cast<size_t>(leaves_[a])].begin < tcells[static_cast<size_t>(leaves_[b])].begin;
  });
  double running = 0;
  for (const size_t li : along) {
    const double middle = running + 0.5 * cost[li];  // the leaf goes to the part its cost's middle falls in
    running += cost[li];
    const int owner = std::min(share_.parts - 1, static_cast<int>(middle / total * share_.parts));
    owned_[li] = owner == share_.part;
  }
  // The part's M2L and L2L: only into its leaves and their ancestors (the same sums, in the same
  // order, as in one process).
  std::fill(needed_.begin(), needed_.end(), 0);
  for (size_t li = 0; li < leaves_.size(); ++li)
    if (owned_[li])
      for (int a = leaves_[li]; a >= 0 && !needed_[static_cast<size_t>(a)]; a = tcells[static_cast<size_t>(a)].parent)
        needed_[static_cast<size_t>(a)] = 1;
}

void FmmPlan::apply(const double* gamma, Points& out) {
  out.setZero(3, num_targets_);
  if (direct_) {
    const auto t0 = Clock::now();
    direct_plan_->apply(gamma, out);
    stats_.near_s = seconds_since(t0);
    return;
  }
  if (sources_tree_.empty() || num_targets_ == 0) return;
  // The circulations into tree order, then the kernel's quantities of the tree's segments.
  auto t0 = Clock::now();
  std::vector<double>& g = sources_tree_.circulations();
  for (size_t k = 0; k < g.size(); ++k) g[k] = gamma[source_of_[k]];
  prepared_.prepare(eval_.kernel(), sources_tree_.segments());
  const double prepare_s = seconds_since(t0);
  upward_pass();
  downward_pass();
  near_field();
  stats_.near_s += prepare_s;
  share_.sum_counts({&stats_.near_pairs, &stats_.m2p, &stats_.far_terms});  // every part gets the whole's
  stats_.work = fmm_work(stats_, eval_.parameters().order, static_cast<long>(sources_tree_.segments().size()));
  const auto& order = targets_tree_.order();
  for (size_t i = 0; i < order.size(); ++i) {
    const auto j = static_cast<Eigen::Index>(order[i]);
    out(0, j) = su_[i];
    out(1, j) = sv_[i];
    out(2, j) = sw_[i];
  }
  share_.sum(out.data(), static_cast<size_t>(out.size()));
}

void FmmPlan::upward_pass() {
  const Octree& S = sources_tree_;
  const SegmentExpansion& expansion = eval_.expansion();
  const auto& scells = S.cells();
  const int ns = static_cast<int>(scells.size());
  const auto ms = static_cast<size_t>(expansion.moment_size()), cs = static_cast<size_t>(expansion.curl_size());
  // P2M puts into each cell with moments the segments of its children without moments (all its own
  // for a leaf); M2M then adds the children's moments level by level from the deepest; then the
  // curl form. Each cell zeroes its own moments, in parallel.
  auto range = [&S](const OctreeCell& c) {
    return SegmentRange::of(S.segments(), static_cast<size_t>(c.begin), static_cast<size_t>(c.end));
  };
  auto t0 = Clock::now();
#pragma omp parallel
  {
    std::vector<double> scratch(static_cast<size_t>(expansion.moment_scratch_size()));
#pragma omp for schedule(dynamic, 4)
    for (int c = 0; c < ns; ++c) {
      const int slot = source_slot_[static_cast<size_t>(c)];
      if (slot < 0) continue;
      const OctreeCell& cell = scells[static_cast<size_t>(c)];
      double* M = moments_.data() + static_cast<size_t>(slot) * ms;
      std::fill(M, M + ms, 0.0);
      if (cell.is_leaf()) {
        expansion.p2m(range(cell), cell.centre, M, scratch.data());
        continue;
      }
      for (int k = 0; k < cell.child_count; ++k) {
        const OctreeCell& child = scells[static_cast<size_t>(cell.first_child + k)];
        if (source_slot_[static_cast<size_t>(cell.first_child + k)] < 0)
          expansion.p2m(range(child), cell.centre, M, scratch.data());
      }
    }
  }
  stats_.p2m_s = seconds_since(t0);
  t0 = Clock::now();
  for (int l = S.levels() - 1; l >= 0; --l) {
    const int begin = S.level_begin(l), end = S.level_begin(l + 1);
#pragma omp parallel
    {
      std::vector<double> scratch(static_cast<size_t>(expansion.moment_scratch_size()));
#pragma omp for schedule(dynamic, 4)
      for (int c = begin; c < end; ++c) {
        const int slot = source_slot_[static_cast<size_t>(c)];
        if (slot < 0) continue;
        const OctreeCell& cell = scells[static_cast<size_t>(c)];
        double* M = moments_.data() + static_cast<size_t>(slot) * ms;
        for (int k = 0; k < cell.child_count; ++k) {
          const int ch = cell.first_child + k;
          const int cslot = source_slot_[static_cast<size_t>(ch)];
          if (cslot >= 0)
            expansion.m2m(moments_.data() + static_cast<size_t>(cslot) * ms, scells[static_cast<size_t>(ch)].centre,
                           cell.centre, M, scratch.data());
        }
        expansion.curl_form(M, curl_.data() + static_cast<size_t>(slot) * cs, scratch.data());
      }
    }
  }
  stats_.m2m_s = seconds_since(t0);
}

void FmmPlan::downward_pass() {
  const Octree& S = sources_tree_;
  const Octree& T = targets_tree_;
  const SegmentExpansion& expansion = eval_.expansion();
  const auto& scells = S.cells();
  const auto& tcells = T.cells();
  const int nt = static_cast<int>(tcells.size());
  const auto cs = static_cast<size_t>(expansion.curl_size()), ls = static_cast<size_t>(expansion.local_size());
  auto curl_of = [&](int c) { return curl_.data() + static_cast<size_t>(source_slot_[static_cast<size_t>(c)]) * cs; };
  auto local_of = [&](int t) { return local_.data() + static_cast<size_t>(local_slot_[static_cast<size_t>(t)]) * ls; };
  // M2L, up to kTargetBlock sources at a time.
  auto t0 = Clock::now();
#pragma omp parallel
  {
    std::vector<double> scratch(static_cast<size_t>(expansion.local_scratch_size()));
    const double* Q[kTargetBlock];
    Vec3 centres[kTargetBlock];
#pragma omp for schedule(dynamic, 2)
    for (int t = 0; t < nt; ++t) {
      if (!needed_[static_cast<size_t>(t)]) continue;  // another part's cells
      if (local_slot_[static_cast<size_t>(t)] >= 0) std::fill(local_of(t), local_of(t) + ls, 0.0);
      const int b = lists_.m2l_begin[static_cast<size_t>(t)], e = lists_.m2l_begin[static_cast<size_t>(t) + 1];
      for (int k0 = b; k0 < e; k0 += kTargetBlock) {
        const int count = std::min(kTargetBlock, e - k0);
        for (int i = 0; i < count; ++i) {
          const int s = lists_.m2l_source[static_cast<size_t>(k0 + i)];
          Q[i] = curl_of(s);
          centres[i] = scells[static_cast<size_t>(s)].centre;
        }
        expansion.m2l(count, Q, centres, tcells[static_cast<size_t>(t)].centre, local_of(t), scratch.data());
      }
    }
  }
  stats_.m2l = static_cast<long>(lists_.m2l_source.size());  // the whole evaluation's, in every part
  stats_.m2l_s = seconds_since(t0);

  // L2L, level by level from the root's children.
  t0 = Clock::now();
  for (int l = 1; l < T.levels(); ++l) {
    const int begin = T.level_begin(l), end = T.level_begin(l + 1);
#pragma omp parallel
    {
      std::vector<double> scratch(static_cast<size_t>(expansion.local_scratch_size()));
#pragma omp for schedule(static)
      for (int t = begin; t < end; ++t) {
        const OctreeCell& c = tcells[static_cast<size_t>(t)];
        if (!needed_[static_cast<size_t>(t)] || local_slot_[static_cast<size_t>(t)] < 0 ||
            local_slot_[static_cast<size_t>(c.parent)] < 0)
          continue;
        expansion.l2l(local_of(c.parent), tcells[static_cast<size_t>(c.parent)].centre, c.centre, local_of(t),
                       scratch.data());
      }
    }
  }
  stats_.l2l_s = seconds_since(t0);

  // Target leaves: L2P, then the M2P and near lists of the leaf and of its ancestors.
  const long nleaves = static_cast<long>(leaves_.size());
  const auto m = static_cast<size_t>(num_targets_);
  su_.assign(m, 0.0);
  sv_.assign(m, 0.0);
  sw_.assign(m, 0.0);
  double *su = su_.data(), *sv = sv_.data(), *sw = sw_.data();

  t0 = Clock::now();
#pragma omp parallel
  {
    std::vector<double> scratch(static_cast<size_t>(expansion.local_scratch_size()));
#pragma omp for schedule(dynamic, 4)
    for (long li = 0; li < nleaves; ++li) {
      const int t = leaves_[static_cast<size_t>(li)];
      if (!owned_[static_cast<size_t>(li)] || local_slot_[static_cast<size_t>(t)] < 0) continue;
      const OctreeCell& c = tcells[static_cast<size_t>(t)];
      const double* U = local_of(t);
      for_target_blocks(T, c, su, sv, sw, [&](const double* tx, const double* ty, const double* tz, double* u, double* v,
                                              double* w) {
        expansion.l2p(U, c.centre, tx, ty, tz, scratch.data(), u, v, w);
      });
    }
  }
  stats_.l2p_s = seconds_since(t0);

}

void FmmPlan::near_field() {
  const Octree& S = sources_tree_;
  const Octree& T = targets_tree_;
  const SegmentExpansion& expansion = eval_.expansion();
  const FmmParameters& prm = eval_.parameters();
  const SegmentKernel& kernel = eval_.kernel();
  const auto& scells = S.cells();
  const auto& tcells = T.cells();
  const long nleaves = static_cast<long>(leaves_.size());
  double *su = su_.data(), *sv = sv_.data(), *sw = sw_.data();
  const P2pSources& sources = prepared_;
  // Near lists of the leaf and its ancestors (P2P), then the leaf's treecode walks, per target block.
  const auto t0 = Clock::now();
  const Acceptance mac = make_acceptance(kernel, prm);
  const double far_bound = VelocityVisitor::far_bound_for(prm.theta, expansion.order());
  long m2p_count = 0, near_pairs = 0, far_terms = 0;
#pragma omp parallel reduction(+ : m2p_count, near_pairs, far_terms)
  {
    std::vector<double> scratch(static_cast<size_t>(expansion.evaluate_scratch_size()));
    std::vector<int> stack;
    stack.reserve(stack_capacity(S));
#pragma omp for schedule(dynamic, 1)
    for (long li = 0; li < nleaves; ++li) {
      if (!owned_[static_cast<size_t>(li)]) continue;
      const int leaf = leaves_[static_cast<size_t>(li)];
      for_target_blocks(T, tcells[static_cast<size_t>(leaf)], su, sv, sw,
                        [&](const double* tx, const double* ty, const double* tz, double* u, double* v, double* w) {
                          VelocityVisitor vis{S, expansion, kernel, curl_.data(), source_slot_.data(), tx, ty, tz,
                                              scratch.data(), u, v, w};
                          vis.prepared = &sources;
                          for (int a = leaf; a >= 0; a = tcells[static_cast<size_t>(a)].parent)
                            for (int k = lists_.near_begin[static_cast<size_t>(a)];
                                 k < lists_.near_begin[static_cast<size_t>(a) + 1]; ++k) {
                              const OctreeCell& src = scells[static_cast<size_t>(lists_.near_source[static_cast<size_t>(k)])];
                              vis.near_range(src.begin, src.end);
                            }
                          Vec3 lo = Vec3::Constant(INFINITY), hi = Vec3::Constant(-INFINITY);
                          for (int i = 0; i < kTargetBlock; ++i) {
                            const Vec3 x(tx[i], ty[i], tz[i]);
                            lo = lo.cwiseMin(x);
                            hi = hi.cwiseMax(x);
                          }
                          TargetSphere sphere{0.5 * (lo + hi), 0.0, tx, ty, tz};
                          for (int i = 0; i < kTargetBlock; ++i)
                            sphere.radius = std::max(sphere.radius, (Vec3(tx[i], ty[i], tz[i]) - sphere.centre).norm());
                          vis.sphere = &sphere;
                          vis.far_bound = far_bound;
                          for (int k = lists_.leaf_begin[static_cast<size_t>(leaf)];
                               k < lists_.leaf_begin[static_cast<size_t>(leaf) + 1]; ++k)
                            traverse(S, sphere, mac, stack, vis, lists_.leaf_source[static_cast<size_t>(k)]);
                          vis.flush();
                          m2p_count += vis.far_evaluations;
                          far_terms += vis.far_terms;
                          near_pairs += vis.near_pairs;
                          return true;
                        });
    }
  }
  stats_.m2p = m2p_count;
  stats_.near_pairs = near_pairs;
  stats_.far_terms = far_terms;
  stats_.near_s = seconds_since(t0);
}

void FmmPlan::release_geometry() {
  sources_tree_ = Octree();
  targets_tree_ = Octree();
  prepared_ = P2pSources();
  std::vector<int>().swap(source_of_);
  direct_plan_.reset();
  num_targets_ = 0;
  direct_ = false;
}

void FmmEvaluator::induced_velocity(const Segments& segments, const Points& targets, Points& out) {
  last_.build(segments, targets, share_);
  last_.apply(segments.gamma.data(), out);
  last_.release_geometry();
}

std::unique_ptr<EvaluationPlan> FmmEvaluator::plan(const Segments& segments, const Points& targets) {
  auto p = std::make_unique<FmmPlan>(*this);
  p->build(segments, targets, share_);
  return p;
}

bool AutoEvaluator::choose_fmm(double pairs) {
  const bool fmm = !(pairs < break_even_ || pairs < retry_at_);
  last_ = fmm ? EvaluatorKind::Fmm : EvaluatorKind::Direct;
  ++(fmm ? choices_.fmm : choices_.direct);
  return fmm;
}

std::vector<double> AutoEvaluator::state() const {
  return {retry_at_, last_ == EvaluatorKind::Fmm ? 1.0 : 0.0, static_cast<double>(choices_.direct),
          static_cast<double>(choices_.fmm), static_cast<double>(choices_.fallbacks)};
}

void AutoEvaluator::set_state(const std::vector<double>& s) {
  if (s.size() != 5) throw std::invalid_argument("auto: a state of 5 numbers expected, got " + std::to_string(s.size()));
  retry_at_ = s[0];
  last_ = s[1] != 0 ? EvaluatorKind::Fmm : EvaluatorKind::Direct;
  choices_.direct = static_cast<long>(s[2]);
  choices_.fmm = static_cast<long>(s[3]);
  choices_.fallbacks = static_cast<long>(s[4]);
}

void AutoEvaluator::record_fmm(const FmmStats& stats, double pairs) {
  // A call with few targets sums directly inside the FMM (exact, and no slower): not a fallback.
  if (!stats.summed_directly && stats.work > kAutoWorkRatio * pairs) {
    retry_at_ = kAutoRetryGrowth * pairs;
    ++choices_.fallbacks;
  } else {
    retry_at_ = 0;
  }
}

namespace {

// Direct summation's interactions in the units of FmmStats::work: (segment, target lane) pairs.
double lane_pairs(const Segments& segments, const Points& targets) {
  const double lanes = static_cast<double>((targets.cols() + kTargetBlock - 1) / kTargetBlock * kTargetBlock);
  return static_cast<double>(segments.size()) * lanes;
}

/// "auto"'s plan: the choice per apply(), a direct and an FMM plan of the geometry made when first chosen.
class AutoPlan final : public EvaluationPlan {
 public:
  AutoPlan(AutoEvaluator& evaluator, DirectEvaluator& direct, const FmmEvaluator& fmm, const Segments& segments,
           const Points& targets)
      : auto_(evaluator), direct_(direct), fmm_(fmm), segments_(segments), targets_(targets),
        pairs_(lane_pairs(segments, targets)), share_(evaluator.share()) {}
  void apply(const double* gamma, Points& out) override {
    if (!auto_.choose_fmm(pairs_)) {
      if (!direct_plan_) direct_plan_ = direct_.plan(segments_, targets_, share_);
      direct_plan_->apply(gamma, out);
      return;
    }
    if (!fmm_plan_) {
      fmm_plan_ = std::make_unique<FmmPlan>(fmm_);
      fmm_plan_->build(segments_, targets_, share_);
    }
    fmm_plan_->apply(gamma, out);
    auto_.record_fmm(fmm_plan_->stats(), pairs_);
  }

 private:
  AutoEvaluator& auto_;
  DirectEvaluator& direct_;
  const FmmEvaluator& fmm_;
  Segments segments_;
  Points targets_;
  double pairs_;
  TargetShare share_;
  std::unique_ptr<EvaluationPlan> direct_plan_;
  std::unique_ptr<FmmPlan> fmm_plan_;
};

}  // namespace

void AutoEvaluator::induced_velocity(const Segments& segments, const Points& targets, Points& out) {
  const double pairs = lane_pairs(segments, targets);
  if (!choose_fmm(pairs)) {
    direct_.induced_velocity(segments, targets, out);
    return;
  }
  fmm_.induced_velocity(segments, targets, out);
  record_fmm(fmm_.last_stats(), pairs);
}

std::unique_ptr<EvaluationPlan> AutoEvaluator::plan(const Segments& segments, const Points& targets) {
  return std::make_unique<AutoPlan>(*this, direct_, fmm_, segments, targets);
}

}  // namespace fastwake
