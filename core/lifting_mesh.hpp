#pragma once
// Lifting surfaces from a mesh file: a structured patch of quadrilaterals with a marked trailing
// edge, turned into the chordwise × spanwise grid the generated surfaces have (so that the
// quarter-chord lattice, spanwise loads and strips work on it as on a flat plate).
#include <array>
#include <string>
#include <vector>

#include "core/geometry.hpp"
#include "core/surface.hpp"

namespace fastwake {

/// How the trailing edge of a mesh patch is found: by the mesh's own line elements (`edges`, node
/// index pairs, e.g. OBJ `l` records), or, when there are none, as the side of the patch furthest
/// along `direction` (the mean of its nodes).
struct TrailingEdgeMark {
  std::vector<std::array<int, 2>> edges;
  Vec3 direction = Vec3::Zero();
};

/// The structured lifting Surface of a mesh that is one patch of nc × ns quadrilaterals (four
/// boundary corners, opposite sides of equal length, every inner node in four panels). Node (i, j)
/// and panel (i, j) follow StructuredGrid: i runs from the leading edge (the side opposite the
/// trailing edge) to the trailing edge, j along the span in the sense that keeps the mesh's own
/// panel orientation (its normals). The reference chord is the mean leading-to-trailing-edge
/// distance. Throws std::invalid_argument saying what is not structured, or where.
Surface make_lifting_mesh(const Mesh& mesh, const TrailingEdgeMark& mark, std::string name, std::string group);

}  // namespace fastwake
