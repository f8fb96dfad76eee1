#include "fmm/octree.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <utility>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace fastwake {
namespace {

constexpr int kBits = 21;  // bits per axis; 3 × 21 = 63-bit keys
constexpr int kMaxLevel = kBits;

// Spreads the low 21 bits of v so that bit i lands at bit 3i.
uint64_t spread(uint64_t v) {
  v &= 0x1fffffULL;
  v = (v | v << 32) & 0x1f00000000ffffULL;
  v = (v | v << 16) & 0x1f0000ff0000ffULL;
  v = (v | v << 8) & 0x100f00f00f00f00fULL;
  v = (v | v << 4) & 0x10c30c30c30c30c3ULL;
  v = (v | v << 2) & 0x1249249249249249ULL;
  return v;
}

// The side of the bounding cube of the box [lo, hi] (> 0 even for one point).
double cube_side(const Vec3& lo, const Vec3& hi) {
  double side = (hi - lo).maxCoeff();
  if (!(side > 0)) side = 1;
  return side * (1.0 + 1e-12);  // keep the largest coordinate strictly inside
}

// Lower corner and side of the bounding cube of the columns of p.
void bounding_cube(const Points& p, Vec3& lo, double& side) {
  if (p.cols() == 0) {
    lo.setZero();
    side = 1;
    return;
  }
  lo = p.rowwise().minCoeff();
  side = cube_side(lo, p.rowwise().maxCoeff());
}

// The end points of piece j of the m equal collinear pieces of the segment a → b (the first and the
// last end exactly on a and b).
void piece_ends(const Vec3& a, const Vec3& b, int j, int m, Vec3& p, Vec3& q) {
  p = j == 0 ? a : a + (b - a) * (static_cast<double>(j) / m);
  q = j + 1 == m ? b : a + (b - a) * (static_cast<double>(j + 1) / m);
}

struct Keyed {
  uint64_t key;
  int index;
  bool operator<(const Keyed& o) const { return key != o.key ? key < o.key : index < o.index; }
};

// Sorts a[0…n) by key, keeping the order of equal keys (a stable LSD radix sort, 11 bits a pass,
// passes where every key has the same digit skipped); tmp has room for n. Started from index order
// it gives the (key, index) order of Keyed::operator<. On the 848,532 pieces of the long-wake
// case's last wake (1 thread, perf samples) the sort took 3.8 % of an FMM evaluation's samples
// against 5.1 % with std::sort: it is the largest part of the tree build.
void radix_sort(Keyed* a, Keyed* tmp, size_t n) {
  constexpr int kDigitBits = 11, kPasses = 6;  // 66 ≥ 63 key bits (8 bits × 8 passes: slower)
  constexpr size_t kBuckets = size_t{1} << kDigitBits;
  if (n < 512) {
    std::sort(a, a + n);
    return;
  }
  std::vector<size_t> count(kBuckets * kPasses, 0);
  for (size_t i = 0; i < n; ++i)
    for (int p = 0; p < kPasses; ++p) ++count[static_cast<size_t>(p) * kBuckets + (a[i].key >> (kDigitBits * p) & (kBuckets - 1))];
  Keyed *from = a, *to = tmp;
  for (int p = 0; p < kPasses; ++p) {
    size_t* c = count.data() + static_cast<size_t>(p) * kBuckets;
    const int shift = kDigitBits * p;
    if (c[from[0].key >> shift & (kBuckets - 1)] == n) continue;  // one digit for all: order unchanged
    size_t sum = 0;
    for (size_t b = 0; b < kBuckets; ++b) sum += std::exchange(c[b], sum);
    for (size_t i = 0; i < n; ++i) to[c[from[i].key >> shift & (kBuckets - 1)]++] = from[i];
    std::swap(from, to);
  }
  if (from != a) std::copy(from, from + n, a);
}

// Sorts the (key, index) pairs of `a` into increasing order, `tmp` as scratch (resized to a's
// size). The order is total, so the result does not depend on the thread count: chunks are sorted
// in parallel (radix_sort), then merged pairwise (keys and indices side by side, so the sort reads
// no other array).
void sort_keyed(std::vector<Keyed>& a, std::vector<Keyed>& tmp) {
  const size_t n = a.size();
  tmp.resize(n);
  int parts = 1;
#ifdef _OPENMP
  if (n >= (size_t{1} << 15)) parts = std::max(1, std::min(omp_get_max_threads(), static_cast<int>(n >> 14)));
#endif
  std::vector<size_t> bound(static_cast<size_t>(parts) + 1);
  for (int k = 0; k <= parts; ++k) bound[static_cast<size_t>(k)] = n * static_cast<size_t>(k) / static_cast<size_t>(parts);
  auto at = [&](int k) { return a.begin() + static_cast<std::ptrdiff_t>(bound[static_cast<size_t>(std::min(k, parts))]); };
#pragma omp parallel for schedule(static) if (parts > 1)
  for (int k = 0; k < parts; ++k) {
    const size_t b = bound[static_cast<size_t>(k)], e = bound[static_cast<size_t>(k) + 1];
    radix_sort(a.data() + b, tmp.data() + b, e - b);
  }
  for (int width = 1; width < parts; width *= 2) {
    auto out = [&](int k) { return tmp.begin() + (at(k) - a.begin()); };
#pragma omp parallel for schedule(static)
    for (int k = 0; k < parts; k += 2 * width) std::merge(at(k), at(k + width), at(k + width), at(k + 2 * width), out(k));
    a.swap(tmp);
  }
}

std::vector<Keyed> sort_by_key(const std::vector<uint64_t>& keys) {
  std::vector<Keyed> a(keys.size()), tmp;
  for (size_t i = 0; i < keys.size(); ++i) a[i] = {keys[i], static_cast<int>(i)};
  sort_keyed(a, tmp);
  return a;
}

// The segments' midpoints (into mid) and their (Morton key, index) pairs in increasing order, the
// keys taken within the midpoints' bounding cube.
std::vector<Keyed> sorted_midpoint_keys(const Segments& s, Points& mid) {
  const size_t n = s.size();
  mid.resize(3, static_cast<Eigen::Index>(n));
#pragma omp parallel for schedule(static)
  for (size_t i = 0; i < n; ++i)
    mid.col(static_cast<Eigen::Index>(i)) = 0.5 * Vec3(s.ax[i] + s.bx[i], s.ay[i] + s.by[i], s.az[i] + s.bz[i]);
  Vec3 lo;
  double side;
  bounding_cube(mid, lo, side);
  std::vector<uint64_t> keys(n);
#pragma omp parallel for schedule(static)
  for (size_t i = 0; i < n; ++i) keys[i] = morton_key(mid.col(static_cast<Eigen::Index>(i)), lo, side);
  return sort_by_key(keys);
}

// The end of the run of keys[b…e) that share keys[b]'s octant at `shift` (the keys of one cell
// agree above it, so key >> shift is non-decreasing there).
int octant_end(const Keyed* keys, int b, int e, int shift) {
  const uint64_t oct = keys[b].key >> shift;
  return static_cast<int>(
      std::partition_point(keys + b, keys + e, [&](const Keyed& k) { return k.key >> shift == oct; }) - keys);
}

Segments point_segments(const Points& p) {
  Segments s;
  s.resize(static_cast<size_t>(p.cols()));
  for (Eigen::Index i = 0; i < p.cols(); ++i) s.set(static_cast<size_t>(i), p.col(i), p.col(i), 0.0, 0.0);
  return s;
}

}  // namespace

Octree::Octree(const Points& points, int leaf_size) : Octree(point_segments(points), leaf_size) {}

uint64_t morton_key(const Vec3& p, const Vec3& lo, double side) {
  const double scale = static_cast<double>(1u << kBits) / side;
  uint64_t q[3];
  for (int d = 0; d < 3; ++d) {
    double c = std::floor((p[d] - lo[d]) * scale);
    c = std::clamp(c, 0.0, static_cast<double>((1u << kBits) - 1));
    q[d] = static_cast<uint64_t>(c);
  }
  return spread(q[0]) | spread(q[1]) << 1 | spread(q[2]) << 2;
}

std::vector<int> morton_order(const Points& points) {
  Vec3 lo;
  double side;
  bounding_cube(points, lo, side);
  std::vector<uint64_t> keys(static_cast<size_t>(points.cols()));
  for (Eigen::Index i = 0; i < points.cols(); ++i) keys[static_cast<size_t>(i)] = morton_key(points.col(i), lo, side);
  const std::vector<Keyed> sorted = sort_by_key(keys);
  std::vector<int> order(sorted.size());
  for (size_t i = 0; i < sorted.size(); ++i) order[i] = sorted[i].index;
  return order;
}

Octree::Octree(const Segments& s, int leaf_size) { build(s, leaf_size); }

void Octree::build(const Segments& s, int leaf_size, const std::vector<size_t>* pieces, std::vector<int>* source) {
  if (leaf_size < 1) throw std::invalid_argument("Octree: leaf_size must be at least 1");
  if (pieces && (pieces->size() != s.size() + 1 || pieces->front() != 0))
    throw std::invalid_argument("Octree: pieces must hold segments + 1 offsets from 0");
  leaf_size_ = leaf_size;
  cells_.clear();
  level_begin_.clear();
  const size_t n = pieces ? pieces->back() : s.size();
  if (source) source->resize(n);
  if (n == 0) {
    order_.clear();
    sorted_.resize(0);
    level_begin_ = {0};
    return;
  }
  // Piece k: its segment and end points, those split_long_segments writes (bit for bit), so a
  // tree over cut pieces needs no copy of them besides the one in tree order.
  std::vector<int> segment_of;
  if (pieces) {
    segment_of.resize(n);
#pragma omp parallel for schedule(static)
    for (size_t i = 0; i < s.size(); ++i)
      for (size_t k = (*pieces)[i]; k < (*pieces)[i + 1]; ++k) segment_of[k] = static_cast<int>(i);
  }
  auto piece = [&](size_t k, Vec3& p, Vec3& q) {
    const size_t i = pieces ? static_cast<size_t>(segment_of[k]) : k;
    const Vec3 a(s.ax[i], s.ay[i], s.az[i]), b(s.bx[i], s.by[i], s.bz[i]);
    if (!pieces) {
      p = a;
      q = b;
      return i;
    }
    piece_ends(a, b, static_cast<int>(k - (*pieces)[i]), static_cast<int>((*pieces)[i + 1] - (*pieces)[i]), p, q);
    return i;
  };
  auto midpoint = [&](size_t k) {
    Vec3 p, q;
    piece(k, p, q);
    return Vec3(0.5 * Vec3(p.x() + q.x(), p.y() + q.y(), p.z() + q.z()));
  };

  // Morton keys of the midpoints within their bounding cube.
  double lo_x = INFINITY, lo_y = INFINITY, lo_z = INFINITY, hi_x = -INFINITY, hi_y = -INFINITY, hi_z = -INFINITY;
#pragma omp parallel for schedule(static) reduction(min : lo_x, lo_y, lo_z) reduction(max : hi_x, hi_y, hi_z)
  for (size_t k = 0; k < n; ++k) {
    const Vec3 m = midpoint(k);
    lo_x = std::min(lo_x, m.x()); lo_y = std::min(lo_y, m.y()); lo_z = std::min(lo_z, m.z());
    hi_x = std::max(hi_x, m.x()); hi_y = std::max(hi_y, m.y()); hi_z = std::max(hi_z, m.z());
  }
  const Vec3 lo(lo_x, lo_y, lo_z);
  const double side = cube_side(lo, Vec3(hi_x, hi_y, hi_z));
  std::vector<Keyed> keyed(n);
  {
    std::vector<Keyed> scratch;
#pragma omp parallel for schedule(static)
    for (size_t k = 0; k < n; ++k) keyed[k] = {morton_key(midpoint(k), lo, side), static_cast<int>(k)};
    sort_keyed(keyed, scratch);
  }

  order_.resize(n);
  sorted_.resize(n);
  std::vector<unsigned char> cut(pieces ? n : 0);  // per tree-order piece: cut from a longer segment
#pragma omp parallel for schedule(static)
  for (size_t i = 0; i < n; ++i) {
    const auto k = static_cast<size_t>(keyed[i].index);
    order_[i] = keyed[i].index;
    Vec3 p, q;
    const size_t j = piece(k, p, q);
    sorted_.set(i, p, q, s.gamma[j], s.rc[j]);
    if (source) (*source)[i] = static_cast<int>(j);
    if (pieces) cut[i] = (*pieces)[j + 1] - (*pieces)[j] > 1;
  }
  // Breadth-first: cells are processed in index order, each appending its children as one block,
  // so levels and sibling groups are contiguous and parents precede children.
  OctreeCell root;
  root.begin = 0;
  root.end = static_cast<int>(n);
  cells_.push_back(root);
  for (size_t c = 0; c < cells_.size(); ++c) {
    const int level = cells_[c].level;
    if (level == static_cast<int>(level_begin_.size())) level_begin_.push_back(static_cast<int>(c));
    if (cells_[c].size() <= leaf_size || level >= kMaxLevel) continue;
    const int shift = 3 * (kBits - 1 - level);
    const int first = static_cast<int>(cells_.size());
    int b = cells_[c].begin;
    const int e = cells_[c].end;
    while (b < e) {
      const int k = octant_end(keyed.data(), b, e, shift);
      OctreeCell child;
      child.begin = b;
      child.end = k;
      child.parent = static_cast<int>(c);
      child.level = level + 1;
      cells_.push_back(child);
      b = k;
    }
    cells_[c].first_child = first;
    cells_[c].child_count = static_cast<int>(cells_.size()) - first;
  }
  level_begin_.push_back(static_cast<int>(cells_.size()));

  // Geometry, from the deepest level up. A leaf takes the bounding box of its end points and its
  // largest core from its segments, an inner cell from its children (min and max: the same values).
  // The radius is the largest distance from the centre to an end point, found without visiting
  // every segment below: a subtree whose covering sphere lies strictly inside the radius found so
  // far holds no end point as far (a margin of 1e-12 covers the rounding of that bound), so the
  // result is the full scan's, bit for bit (tests/treecode_test.cpp). The subtree with the largest
  // bound is searched first, so the far end points set the radius early.
  const int nlevels = static_cast<int>(level_begin_.size()) - 1;
  std::vector<Vec3> box_lo(cells_.size()), box_hi(cells_.size());
  auto end_points_max = [&](int begin, int end, const Vec3& centre, double r2) {
    for (int i = begin; i < end; ++i) {
      const auto j = static_cast<size_t>(i);
      const Vec3 a(sorted_.ax[j], sorted_.ay[j], sorted_.az[j]), bb(sorted_.bx[j], sorted_.by[j], sorted_.bz[j]);
      r2 = std::max({r2, (a - centre).squaredNorm(), (bb - centre).squaredNorm()});
    }
    return r2;
  };
  for (int l = nlevels - 1; l >= 0; --l) {
#pragma omp parallel
    {
      std::vector<std::pair<double, int>> stack, kids;
#pragma omp for schedule(dynamic, 16)
      for (int ci = level_begin_[static_cast<size_t>(l)]; ci < level_begin_[static_cast<size_t>(l) + 1]; ++ci) {
        OctreeCell& cell = cells_[static_cast<size_t>(ci)];
        Vec3 bmin = Vec3::Constant(INFINITY), bmax = Vec3::Constant(-INFINITY);
        double rc_max = 0, rc_cut = 0;
        if (cell.is_leaf()) {
          for (int i = cell.begin; i < cell.end; ++i) {
            const auto j = static_cast<size_t>(i);
            const Vec3 a(sorted_.ax[j], sorted_.ay[j], sorted_.az[j]), bb(sorted_.bx[j], sorted_.by[j], sorted_.bz[j]);
            bmin = bmin.cwiseMin(a).cwiseMin(bb);
            bmax = bmax.cwiseMax(a).cwiseMax(bb);
            rc_max = std::max(rc_max, std::abs(sorted_.rc[j]));
            if (!cut.empty() && cut[j]) rc_cut = std::max(rc_cut, std::abs(sorted_.rc[j]));
          }
        } else {
          for (int k = cell.first_child; k < cell.first_child + cell.child_count; ++k) {
            bmin = bmin.cwiseMin(box_lo[static_cast<size_t>(k)]);
            bmax = bmax.cwiseMax(box_hi[static_cast<size_t>(k)]);
            rc_max = std::max(rc_max, cells_[static_cast<size_t>(k)].rc_max);
            rc_cut = std::max(rc_cut, cells_[static_cast<size_t>(k)].rc_cut);
          }
        }
        box_lo[static_cast<size_t>(ci)] = bmin;
        box_hi[static_cast<size_t>(ci)] = bmax;
        cell.centre = 0.5 * (bmin + bmax);
        cell.rc_max = rc_max;
        cell.rc_cut = rc_cut;
        // Depth-first over the cell's subtree (the cell itself first, never skipped), the largest
        // bound on top of the stack.
        double r2 = 0;
        stack.assign(1, {INFINITY, ci});
        while (!stack.empty()) {
          const auto [bound, k] = stack.back();
          stack.pop_back();
          if (bound * (1 + 1e-12) < std::sqrt(r2)) continue;
          const OctreeCell& sub = cells_[static_cast<size_t>(k)];
          if (sub.is_leaf()) {
            r2 = end_points_max(sub.begin, sub.end, cell.centre, r2);
            continue;
          }
          kids.clear();
          for (int c = sub.first_child; c < sub.first_child + sub.child_count; ++c) {
            const OctreeCell& ch = cells_[static_cast<size_t>(c)];
            kids.emplace_back((ch.centre - cell.centre).norm() + ch.radius, c);
          }
          std::sort(kids.begin(), kids.end());
          stack.insert(stack.end(), kids.begin(), kids.end());
        }
        cell.radius = std::sqrt(r2);
      }
    }
  }
}

namespace {
double segment_length(const Segments& s, size_t i) {
  const double dx = s.bx[i] - s.ax[i], dy = s.by[i] - s.ay[i], dz = s.bz[i] - s.az[i];
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}
}  // namespace

namespace {
// Offsets of the pieces of each segment when those longer than max_length are cut into
// ⌈length / max_length⌉ equal pieces: segment i gives pieces first[i] … first[i + 1] − 1.
std::vector<size_t> piece_offsets(const Segments& in, double max_length) {
  const size_t n = in.size();
  std::vector<size_t> first(n + 1, 0);
#pragma omp parallel for schedule(static)
  for (size_t i = 0; i < n; ++i) {
    const double len = segment_length(in, i);
    first[i + 1] = max_length > 0 && len > max_length ? static_cast<size_t>(std::min(1e6, std::ceil(len / max_length))) : 1;
  }
  for (size_t i = 0; i < n; ++i) first[i + 1] += first[i];
  return first;
}
}  // namespace

long split_long_segments(const Segments& in, double max_length, Segments& out, std::vector<int>* origin) {
  const size_t n = in.size();
  const std::vector<size_t> first = piece_offsets(in, max_length);
  const size_t total = first[n];
  out.resize(total);
#pragma omp parallel for schedule(static)
  for (size_t i = 0; i < n; ++i) {
    const int m = static_cast<int>(first[i + 1] - first[i]);
    const Vec3 a(in.ax[i], in.ay[i], in.az[i]), b(in.bx[i], in.by[i], in.bz[i]);
    size_t k = first[i];
    for (int j = 0; j < m; ++j, ++k) {
      Vec3 p, q;
      piece_ends(a, b, j, m, p, q);
      out.set(k, p, q, in.gamma[i], in.rc[i]);
    }
  }
  if (origin) {
    origin->resize(total);
    for (size_t i = 0; i < n; ++i)
      for (size_t k = first[i]; k < first[i + 1]; ++k) (*origin)[k] = static_cast<int>(i);
  }
  return static_cast<long>(total - n);
}

double median_leaf_extent(const Octree& tree) {
  const Segments& s = tree.segments();
  std::vector<double> extent;
  for (const OctreeCell& c : tree.cells()) {
    if (!c.is_leaf()) continue;
    Vec3 lo = Vec3::Constant(INFINITY), hi = Vec3::Constant(-INFINITY);
    for (int i = c.begin; i < c.end; ++i) {
      const auto k = static_cast<size_t>(i);
      const Vec3 m = 0.5 * Vec3(s.ax[k] + s.bx[k], s.ay[k] + s.by[k], s.az[k] + s.bz[k]);
      lo = lo.cwiseMin(m);
      hi = hi.cwiseMax(m);
    }
    extent.push_back((hi - lo).norm());
  }
  if (extent.empty()) return 0;
  const auto mid = extent.begin() + static_cast<std::ptrdiff_t>(extent.size() / 2);
  std::nth_element(extent.begin(), mid, extent.end());
  return *mid;
}

double median_leaf_extent(const Segments& s, int leaf_size) {
  if (leaf_size < 1) throw std::invalid_argument("median_leaf_extent: leaf_size must be at least 1");
  const size_t n = s.size();
  if (n == 0) return 0;
  Points mid;
  const std::vector<Keyed> sorted = sorted_midpoint_keys(s, mid);
  // The Octree's splitting rule, depth first: only the leaves' ranges are needed.
  struct Range {
    int begin, end, level;
  };
  std::vector<Range> stack{{0, static_cast<int>(n), 0}};
  std::vector<double> extent;
  while (!stack.empty()) {
    const Range r = stack.back();
    stack.pop_back();
    if (r.end - r.begin > leaf_size && r.level < kMaxLevel) {
      const int shift = 3 * (kBits - 1 - r.level);
      for (int b = r.begin; b < r.end;) {
        const int k = octant_end(sorted.data(), b, r.end, shift);
        stack.push_back({b, k, r.level + 1});
        b = k;
      }
      continue;
    }
    Vec3 lo = Vec3::Constant(INFINITY), hi = Vec3::Constant(-INFINITY);
    for (int i = r.begin; i < r.end; ++i) {
      const Vec3 m = mid.col(sorted[static_cast<size_t>(i)].index);
      lo = lo.cwiseMin(m);
      hi = hi.cwiseMax(m);
    }
    extent.push_back((hi - lo).norm());
  }
  const auto at = extent.begin() + static_cast<std::ptrdiff_t>(extent.size() / 2);
  std::nth_element(extent.begin(), at, extent.end());
  return *at;
}

double longest_segment(const Segments& s) {
  double longest = 0;
  for (size_t i = 0; i < s.size(); ++i) longest = std::max(longest, segment_length(s, i));
  return longest;
}

void build_source_tree(Octree& tree, const Segments& segments, int leaf_size, double split_factor, long* pieces,
                       std::vector<int>* source, double min_length) {
  if (pieces) *pieces = 0;
  const double length = split_factor > 0 ? split_factor * median_leaf_extent(segments, leaf_size) : 0.0;
  if (!(length > 0) || length < min_length || longest_segment(segments) <= length) {
    tree.build(segments, leaf_size, nullptr, source);
    return;
  }
  const std::vector<size_t> first = piece_offsets(segments, length);
  if (pieces) *pieces = static_cast<long>(first.back() - segments.size());
  tree.build(segments, leaf_size, &first, source);
}

Octree source_tree(const Segments& segments, int leaf_size, double split_factor, long* pieces,
                   std::vector<int>* source, double min_length) {
  Octree tree;
  build_source_tree(tree, segments, leaf_size, split_factor, pieces, source, min_length);
  return tree;
}

}  // namespace fastwake
