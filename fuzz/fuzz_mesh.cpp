// The OBJ reader, then what a case does with the mesh: the closed-surface check, the
// self-intersection and inside-the-body tests of `check`, and the structured-patch recovery of a
// lifting mesh (trailing edge from the file's lines, else +x).
#include <cstdint>

#include "core/closed_body.hpp"
#include "core/intersections.hpp"
#include "core/lifting_mesh.hpp"
#include "core/mesh_io.hpp"
#include "fuzz_input.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto file = fastwake_fuzz::put("mesh.obj", data, size);
  try {
    const fastwake::ObjImport in = fastwake::read_obj(file, 1e-9);
    in.mesh.validate();
    (void)fastwake::check_closed_mesh(in.mesh).problem();
    (void)fastwake::find_self_intersection(in.mesh);
    (void)fastwake::panels_inside(in.mesh, in.mesh);
    fastwake::TrailingEdgeMark mark;
    mark.edges = in.lines;
    if (mark.edges.empty()) mark.direction = fastwake::Vec3(1, 0, 0);
    (void)fastwake::make_lifting_mesh(in.mesh, mark, "s", "s");
  } catch (const fastwake::MeshFileError&) {
  } catch (const std::invalid_argument&) {  // Mesh::validate and make_lifting_mesh: the case layer's InputError
  }
  return 0;
}
