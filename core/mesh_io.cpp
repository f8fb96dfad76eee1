#include "core/mesh_io.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include "core/point_search.hpp"

namespace fastwake {

ObjImport read_obj(const std::filesystem::path& file, double merge_tolerance) {
  std::ifstream in(file);
  if (!in) throw MeshFileError(file.string() + ": cannot open mesh file");
  std::vector<Vec3> verts;
  std::vector<Eigen::Vector4i> faces;
  std::string line;
  int lineno = 0;
  auto fail = [&](const std::string& what) { throw MeshFileError(file.string() + ":" + std::to_string(lineno) + ": " + what); };
  while (std::getline(in, line)) {
    ++lineno;
    std::istringstream ss(line);
    std::string tag;
    if (!(ss >> tag) || tag[0] == '#') continue;
    if (tag == "v") {
      Vec3 v;
      if (!(ss >> v.x() >> v.y() >> v.z()) || !v.allFinite()) fail("expected 'v x y z' with three finite numbers");
      verts.push_back(v);
    } else if (tag == "f") {
      std::vector<int> idx;
      for (std::string tok; ss >> tok;) {
        const std::string head = tok.substr(0, tok.find('/'));
        long k = 0;
        try {
          size_t used = 0;
          k = std::stol(head, &used);
          if (used != head.size()) throw std::invalid_argument("trailing");
        } catch (const std::exception&) {
          fail("bad vertex index '" + tok + "' in a face");
        }
        if (k < 0) k += static_cast<long>(verts.size()) + 1;
        if (k < 1 || k > static_cast<long>(verts.size()))
          fail("face refers to vertex " + head + " but only " + std::to_string(verts.size()) + " are defined so far");
        idx.push_back(static_cast<int>(k - 1));
      }
      if (idx.size() < 3) fail("a face needs at least 3 vertices");
      if (idx.size() == 3) faces.emplace_back(idx[0], idx[1], idx[2], idx[2]);
      else if (idx.size() == 4) faces.emplace_back(idx[0], idx[1], idx[2], idx[3]);
      else
        for (size_t k = 1; k + 1 < idx.size(); ++k) faces.emplace_back(idx[0], idx[k], idx[k + 1], idx[k + 1]);
    }
  }
  if (faces.empty()) throw MeshFileError(file.string() + ": no faces ('f' lines) in the mesh file");
  return merged_mesh(verts, faces, merge_tolerance);
}

ObjImport merged_mesh(const std::vector<Vec3>& verts, const std::vector<Eigen::Vector4i>& faces, double merge_tolerance) {
  ObjImport out;
  out.file_vertices = static_cast<int>(verts.size());
  Points p(3, static_cast<Eigen::Index>(verts.size()));
  for (size_t i = 0; i < verts.size(); ++i) p.col(static_cast<Eigen::Index>(i)) = verts[i];
  int unique = 0;
  const std::vector<int> map = merge_coincident(p, merge_tolerance, unique);
  out.merged_nodes = out.file_vertices - unique;
  // Faces on merged nodes; a face whose corners collapse is dropped, a quad that loses one
  // corner becomes a triangle (its last node repeated).
  std::vector<Eigen::Vector4i> kept;
  for (const auto& f : faces) {
    std::vector<int> c;
    for (int k = 0; k < 4; ++k) {
      const int n = map[static_cast<size_t>(f(k))];
      if (std::find(c.begin(), c.end(), n) == c.end()) c.push_back(n);
    }
    if (c.size() < 3) {
      ++out.dropped_faces;
      continue;
    }
    kept.emplace_back(c[0], c[1], c[2], c.size() == 4 ? c[3] : c[2]);
  }
  // Drop unused nodes (renumbered in order of first use by a face).
  std::vector<int> renum(static_cast<size_t>(unique), -1);
  std::vector<int> order;
  for (auto& f : kept)
    for (int k = 0; k < 4; ++k) {
      int& r = renum[static_cast<size_t>(f(k))];
      if (r < 0) {
        r = static_cast<int>(order.size());
        order.push_back(f(k));
      }
      f(k) = r;
    }
  std::vector<Vec3> merged(static_cast<size_t>(unique));
  for (size_t i = 0; i < verts.size(); ++i) merged[static_cast<size_t>(map[i])] = verts[i];
  out.mesh.nodes.resize(3, static_cast<Eigen::Index>(order.size()));
  for (size_t i = 0; i < order.size(); ++i) out.mesh.nodes.col(static_cast<Eigen::Index>(i)) = merged[static_cast<size_t>(order[i])];
  out.mesh.panels.resize(4, static_cast<Eigen::Index>(kept.size()));
  for (size_t i = 0; i < kept.size(); ++i) out.mesh.panels.col(static_cast<Eigen::Index>(i)) = kept[i];
  return out;
}

ObjImport read_mesh_library(const std::filesystem::path& file, double merge_tolerance) {
  if (!std::filesystem::exists(file)) throw MeshFileError(file.string() + ": cannot open mesh file");
  Assimp::Importer importer;
  // The node hierarchy's transforms baked into the vertices; nothing else changed (no vertex
  // joining or triangulation: the merge below and the quads are FastWake's own).
  const aiScene* scene = importer.ReadFile(file.string(), aiProcess_PreTransformVertices);
  if (!scene || (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE))
    throw MeshFileError(file.string() + ": " + (importer.GetErrorString()[0] ? importer.GetErrorString() : "cannot read the mesh"));
  std::vector<Vec3> verts;
  std::vector<Eigen::Vector4i> faces;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh& mesh = *scene->mMeshes[m];
    const int base = static_cast<int>(verts.size());
    for (unsigned v = 0; v < mesh.mNumVertices; ++v) {
      const aiVector3D& x = mesh.mVertices[v];
      const Vec3 p(x.x, x.y, x.z);
      if (!p.allFinite())
        throw MeshFileError(file.string() + ": vertex " + std::to_string(v + 1) + " of mesh " + std::to_string(m + 1) +
                            " has a coordinate that is not a finite number");
      verts.push_back(p);
    }
    for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
      const aiFace& face = mesh.mFaces[f];
      if (face.mNumIndices < 3) continue;  // points and lines are no panels
      const unsigned* k = face.mIndices;
      auto at = [&](unsigned i) { return base + static_cast<int>(k[i]); };
      if (face.mNumIndices == 3) faces.emplace_back(at(0), at(1), at(2), at(2));
      else if (face.mNumIndices == 4) faces.emplace_back(at(0), at(1), at(2), at(3));
      else
        for (unsigned i = 1; i + 1 < face.mNumIndices; ++i) faces.emplace_back(at(0), at(i), at(i + 1), at(i + 1));
    }
  }
  if (faces.empty()) throw MeshFileError(file.string() + ": no faces in the mesh file");
  return merged_mesh(verts, faces, merge_tolerance);
}

ObjImport read_mesh(const std::filesystem::path& file, double merge_tolerance) {
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".obj" ? read_obj(file, merge_tolerance) : read_mesh_library(file, merge_tolerance);
}

}  // namespace fastwake
