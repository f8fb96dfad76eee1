#pragma once
// Surface-mesh import: Wavefront OBJ. Only the case layer calls this (the one layer that reads files).
#include <filesystem>
#include <stdexcept>

#include "core/geometry.hpp"

namespace fastwake {

class MeshFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ObjImport {
  Mesh mesh;
  int file_vertices = 0;   ///< `v` lines read
  int merged_nodes = 0;    ///< vertices merged into another (coincident within the tolerance)
  int dropped_faces = 0;   ///< faces that collapsed to fewer than 3 distinct nodes after merging
};

/// Reads `v x y z` and `f a b c [d …]` lines (indices 1-based, negative from the end, `a/t/n` forms
/// accepted; faces with more than four corners are split into a triangle fan; other lines
/// ignored). Vertices closer than `merge_tolerance` are merged (k-d tree, core/point_search) and
/// faces rebuilt on the merged nodes; unused vertices are dropped. Face order gives the normals
/// as in docs/cli.md, "Conventions" (counter-clockwise seen from the normal side: OBJ's own convention).
/// Throws MeshFileError "FILE:LINE: what" on bad input.
ObjImport read_obj(const std::filesystem::path& file, double merge_tolerance);

}  // namespace fastwake
