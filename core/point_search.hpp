#pragma once
// Neighbour search among points (k-d tree). The only unit that includes nanoflann: node merging
// of imported meshes and the near-field lists of the GMRES preconditioner both come here.
#include <vector>

#include "core/types.hpp"

namespace fastwake {

/// Compressed lists: the neighbours of point i are index[offset[i] … offset[i+1]), ascending.
struct NeighbourLists {
  std::vector<int> offset;
  std::vector<int> index;
  int count(int i) const { return offset[static_cast<size_t>(i) + 1] - offset[static_cast<size_t>(i)]; }
};

/// For every query column, the points of `points` within distance `radius` (itself included
/// when it is one of them).
NeighbourLists radius_neighbours(const Points& points, const Points& queries, double radius);

/// Coincident-point merging: map[i] is the representative (the lowest index) of the points within
/// `tolerance` of point i (transitively), renumbered 0 … unique−1 in order of first appearance.
std::vector<int> merge_coincident(const Points& points, double tolerance, int& unique);

}  // namespace fastwake
