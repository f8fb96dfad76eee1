#pragma once
// Surface-mesh import: Wavefront OBJ by FastWake's own reader (messages with line numbers), every
// other format (STL, PLY, glTF, 3MF, …) through the Open Asset Import Library (Debian's
// libassimp-dev). Only the case layer calls this (the one layer that reads files).
#include <array>
#include <filesystem>
#include <stdexcept>
#include <vector>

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
  /// The file's line elements (OBJ `l`, Gmsh 2-node lines, Assimp line primitives) as node pairs
  /// of the merged mesh: what marks a lifting mesh's trailing edge. Lines off the faces' nodes
  /// and lines that collapse are dropped.
  std::vector<std::array<int, 2>> lines;
};

/// Reads `v x y z`, `f a b c [d …]` and `l a b [c …]` (polyline) lines (indices 1-based, negative from the end, `a/t/n` forms
/// accepted; faces with more than four corners are split into a triangle fan; other lines
/// ignored). Vertices closer than `merge_tolerance` are merged (k-d tree, core/point_search) and
/// faces rebuilt on the merged nodes; unused vertices are dropped. Face order gives the normals
/// as in docs/cli.md, "Conventions" (counter-clockwise seen from the normal side: OBJ's own convention).
/// Throws MeshFileError "FILE:LINE: what" on bad input.
ObjImport read_obj(const std::filesystem::path& file, double merge_tolerance);

/// The same for any format the Open Asset Import Library reads (STL, ASCII or binary; PLY; and
/// more), every mesh of the file's scene with its node transforms applied; points and lines are
/// skipped, polygons of more than four corners become triangle fans, and the vertices are merged
/// as read_obj() merges them. Throws MeshFileError "FILE: what".
ObjImport read_mesh_library(const std::filesystem::path& file, double merge_tolerance);

/// The same for a Gmsh mesh (.msh, any version Gmsh reads) through Gmsh's own API (Debian's
/// libgmsh-dev): every 3-node triangle and 4-node quadrangle of the file's surfaces, in Gmsh's
/// node order; other surface elements are refused. Throws MeshFileError "FILE: what".
ObjImport read_msh(const std::filesystem::path& file, double merge_tolerance);

/// read_obj() for .obj files (any case of the extension), read_msh() for .msh, read_mesh_library()
/// for the others.
ObjImport read_mesh(const std::filesystem::path& file, double merge_tolerance);

/// The mesh of these vertices and faces (4 indices; a triangle repeats its last) with vertices
/// closer than merge_tolerance merged, collapsed faces dropped and unused vertices removed.
ObjImport merged_mesh(const std::vector<Vec3>& verts, const std::vector<Eigen::Vector4i>& faces, double merge_tolerance,
                      const std::vector<std::array<int, 2>>& lines = {});

}  // namespace fastwake
