#include "fmm/octree.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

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

// Lower corner and side of the bounding cube of the columns of p (side > 0 even for one point).
void bounding_cube(const Points& p, Vec3& lo, double& side) {
  if (p.cols() == 0) {
    lo.setZero();
    side = 1;
    return;
  }
  lo = p.rowwise().minCoeff();
  const Vec3 hi = p.rowwise().maxCoeff();
  side = (hi - lo).maxCoeff();
  if (!(side > 0)) side = 1;
  side *= 1.0 + 1e-12;  // keep the largest coordinate strictly inside
}

struct Keyed {
  uint64_t key;
  int index;
  bool operator<(const Keyed& o) const { return key != o.key ? key < o.key : index < o.index; }
};

// (key, index) pairs in increasing order. The order is total, so the result does not depend on the
// thread count: chunks are sorted in parallel, then merged pairwise (keys and indices side by side,
// so the sort reads no other array).
std::vector<Keyed> sort_by_key(const std::vector<uint64_t>& keys) {
  const size_t n = keys.size();
  std::vector<Keyed> a(n);
  for (size_t i = 0; i < n; ++i) a[i] = {keys[i], static_cast<int>(i)};
  int parts = 1;
#ifdef _OPENMP
  if (n >= (size_t{1} << 15)) parts = std::max(1, std::min(omp_get_max_threads(), static_cast<int>(n >> 14)));
#endif
  std::vector<size_t> bound(static_cast<size_t>(parts) + 1);
  for (int k = 0; k <= parts; ++k) bound[static_cast<size_t>(k)] = n * static_cast<size_t>(k) / static_cast<size_t>(parts);
  auto at = [&](int k) { return a.begin() + static_cast<std::ptrdiff_t>(bound[static_cast<size_t>(std::min(k, parts))]); };
#pragma omp parallel for schedule(static) if (parts > 1)
  for (int k = 0; k < parts; ++k) std::sort(at(k), at(k + 1));
  std::vector<Keyed> merged(parts > 1 ? n : 0);
  for (int width = 1; width < parts; width *= 2) {
    auto out = [&](int k) { return merged.begin() + (at(k) - a.begin()); };
#pragma omp parallel for schedule(static)
    for (int k = 0; k < parts; k += 2 * width) std::merge(at(k), at(k + width), at(k + width), at(k + 2 * width), out(k));
    a.swap(merged);
  }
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
int octant_end(const uint64_t* keys, int b, int e, int shift) {
  const uint64_t oct = keys[b] >> shift;
  return static_cast<int>(std::partition_point(keys + b, keys + e, [&](uint64_t k) { return k >> shift == oct; }) - keys);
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

Octree::Octree(const Segments& s, int leaf_size) : leaf_size_(leaf_size) {
  if (leaf_size < 1) throw std::invalid_argument("Octree: leaf_size must be at least 1");
  const size_t n = s.size();
  if (n == 0) {
    level_begin_ = {0};
    return;
  }

  Points mid;
  const std::vector<Keyed> sorted = sorted_midpoint_keys(s, mid);

  order_.resize(n);
  sorted_.resize(n);
  std::vector<uint64_t> sorted_keys(n);
#pragma omp parallel for schedule(static)
  for (size_t i = 0; i < n; ++i) {
    const auto j = static_cast<size_t>(sorted[i].index);
    order_[i] = sorted[i].index;
    sorted_keys[i] = sorted[i].key;
    sorted_.ax[i] = s.ax[j]; sorted_.ay[i] = s.ay[j]; sorted_.az[i] = s.az[j];
    sorted_.bx[i] = s.bx[j]; sorted_.by[i] = s.by[j]; sorted_.bz[i] = s.bz[j];
    sorted_.gamma[i] = s.gamma[j]; sorted_.rc[i] = s.rc[j];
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
      const int k = octant_end(sorted_keys.data(), b, e, shift);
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

  // Geometry: bounding box of the end points, then the covering radius.
#pragma omp parallel for schedule(dynamic, 16)
  for (size_t c = 0; c < cells_.size(); ++c) {
    OctreeCell& cell = cells_[c];
    Vec3 bmin = Vec3::Constant(INFINITY), bmax = Vec3::Constant(-INFINITY);
    double rc_max = 0;
    for (int i = cell.begin; i < cell.end; ++i) {
      const auto j = static_cast<size_t>(i);
      const Vec3 a(sorted_.ax[j], sorted_.ay[j], sorted_.az[j]), bb(sorted_.bx[j], sorted_.by[j], sorted_.bz[j]);
      bmin = bmin.cwiseMin(a).cwiseMin(bb);
      bmax = bmax.cwiseMax(a).cwiseMax(bb);
      rc_max = std::max(rc_max, std::abs(sorted_.rc[j]));
    }
    cell.centre = 0.5 * (bmin + bmax);
    double r2 = 0;
    for (int i = cell.begin; i < cell.end; ++i) {
      const auto j = static_cast<size_t>(i);
      const Vec3 a(sorted_.ax[j], sorted_.ay[j], sorted_.az[j]), bb(sorted_.bx[j], sorted_.by[j], sorted_.bz[j]);
      r2 = std::max({r2, (a - cell.centre).squaredNorm(), (bb - cell.centre).squaredNorm()});
    }
    cell.radius = std::sqrt(r2);
    cell.rc_max = rc_max;
  }
}

namespace {
double segment_length(const Segments& s, size_t i) {
  const double dx = s.bx[i] - s.ax[i], dy = s.by[i] - s.ay[i], dz = s.bz[i] - s.az[i];
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}
}  // namespace

long split_long_segments(const Segments& in, double max_length, Segments& out) {
  const size_t n = in.size();
  std::vector<size_t> first(n + 1, 0);  // first piece of segment i; first[n] = the total
#pragma omp parallel for schedule(static)
  for (size_t i = 0; i < n; ++i) {
    const double len = segment_length(in, i);
    first[i + 1] = max_length > 0 && len > max_length ? static_cast<size_t>(std::min(1e6, std::ceil(len / max_length))) : 1;
  }
  for (size_t i = 0; i < n; ++i) first[i + 1] += first[i];
  const size_t total = first[n];
  out.resize(total);
#pragma omp parallel for schedule(static)
  for (size_t i = 0; i < n; ++i) {
    const int m = static_cast<int>(first[i + 1] - first[i]);
    const Vec3 a(in.ax[i], in.ay[i], in.az[i]), b(in.bx[i], in.by[i], in.bz[i]);
    size_t k = first[i];
    for (int j = 0; j < m; ++j, ++k) {
      const Vec3 p = j == 0 ? a : a + (b - a) * (static_cast<double>(j) / m);
      const Vec3 q = j + 1 == m ? b : a + (b - a) * (static_cast<double>(j + 1) / m);
      out.set(k, p, q, in.gamma[i], in.rc[i]);
    }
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
  std::vector<uint64_t> keys(n);
  for (size_t i = 0; i < n; ++i) keys[i] = sorted[i].key;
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
        const int k = octant_end(keys.data(), b, r.end, shift);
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

Octree source_tree(const Segments& segments, int leaf_size, double split_factor, long* pieces) {
  if (pieces) *pieces = 0;
  if (split_factor <= 0) return Octree(segments, leaf_size);
  const double length = split_factor * median_leaf_extent(segments, leaf_size);
  if (!(length > 0) || longest_segment(segments) <= length) return Octree(segments, leaf_size);
  Segments cut;
  const long added = split_long_segments(segments, length, cut);
  if (pieces) *pieces = added;
  return Octree(cut, leaf_size);
}

}  // namespace fastwake
