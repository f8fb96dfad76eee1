#include "core/point_search.hpp"

#include <algorithm>
#include <numeric>

#include <nanoflann.hpp>

namespace fastwake {

namespace {

/// nanoflann's data-set interface over the columns of a 3×N matrix.
struct Cloud {
  const Points& p;
  size_t kdtree_get_point_count() const { return static_cast<size_t>(p.cols()); }
  double kdtree_get_pt(size_t i, size_t d) const { return p(static_cast<Eigen::Index>(d), static_cast<Eigen::Index>(i)); }
  template <class BBox>
  bool kdtree_get_bbox(BBox&) const { return false; }
};

using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Cloud>, Cloud, 3, int>;

}  // namespace

NeighbourLists radius_neighbours(const Points& points, const Points& queries, double radius) {
  Cloud cloud{points};
  Tree tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(16));
  tree.buildIndex();
  NeighbourLists out;
  out.offset.assign(static_cast<size_t>(queries.cols()) + 1, 0);
  std::vector<std::vector<int>> lists(static_cast<size_t>(queries.cols()));
  nanoflann::SearchParams params;
  params.sorted = false;
#pragma omp parallel
  {
    std::vector<std::pair<int, double>> hits;
#pragma omp for schedule(static)
    for (Eigen::Index q = 0; q < queries.cols(); ++q) {
      const double x[3] = {queries(0, q), queries(1, q), queries(2, q)};
      hits.clear();
      tree.radiusSearch(x, radius * radius, hits, params);  // L2_Simple: squared distances
      auto& l = lists[static_cast<size_t>(q)];
      l.reserve(hits.size());
      for (const auto& h : hits) l.push_back(h.first);
      std::sort(l.begin(), l.end());
    }
  }
  for (size_t q = 0; q < lists.size(); ++q) out.offset[q + 1] = out.offset[q] + static_cast<int>(lists[q].size());
  out.index.reserve(static_cast<size_t>(out.offset.back()));
  for (const auto& l : lists) out.index.insert(out.index.end(), l.begin(), l.end());
  return out;
}

std::vector<int> merge_coincident(const Points& points, double tolerance, int& unique) {
  const NeighbourLists nb = radius_neighbours(points, points, tolerance);
  const int n = static_cast<int>(points.cols());
  // Union–find over the coincidence pairs, the smallest index as the root.
  std::vector<int> parent(static_cast<size_t>(n));
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&parent](int i) {
    while (parent[static_cast<size_t>(i)] != i) i = parent[static_cast<size_t>(i)] = parent[static_cast<size_t>(parent[static_cast<size_t>(i)])];
    return i;
  };
  for (int i = 0; i < n; ++i)
    for (int k = nb.offset[static_cast<size_t>(i)]; k < nb.offset[static_cast<size_t>(i) + 1]; ++k) {
      const int a = find(i), b = find(nb.index[static_cast<size_t>(k)]);
      if (a != b) parent[static_cast<size_t>(std::max(a, b))] = std::min(a, b);
    }
  std::vector<int> map(static_cast<size_t>(n)), label(static_cast<size_t>(n), -1);
  unique = 0;
  for (int i = 0; i < n; ++i) {
    const int r = find(i);
    if (label[static_cast<size_t>(r)] < 0) label[static_cast<size_t>(r)] = unique++;
    map[static_cast<size_t>(i)] = label[static_cast<size_t>(r)];
  }
  return map;
}

}  // namespace fastwake
