#include "core/mesh_io.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <mutex>
#include <sstream>
#include <string>
#include <unordered_map>
#include <vector>

#include <gmsh.h>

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
  std::vector<std::array<int, 2>> lines;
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
    } else if (tag == "f" || tag == "l") {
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
      if (tag == "l") {
        if (idx.size() < 2) fail("a line needs at least 2 vertices");
        for (size_t k = 0; k + 1 < idx.size(); ++k) lines.push_back({idx[k], idx[k + 1]});
        continue;
      }
      if (idx.size() < 3) fail("a face needs at least 3 vertices");
      if (idx.size() == 3) faces.emplace_back(idx[0], idx[1], idx[2], idx[2]);
      else if (idx.size() == 4) faces.emplace_back(idx[0], idx[1], idx[2], idx[3]);
      else
        for (size_t k = 1; k + 1 < idx.size(); ++k) faces.emplace_back(idx[0], idx[k], idx[k + 1], idx[k + 1]);
    }
  }
  if (faces.empty()) throw MeshFileError(file.string() + ": no faces ('f' lines) in the mesh file");
  return merged_mesh(verts, faces, merge_tolerance, lines);
}

ObjImport merged_mesh(const std::vector<Vec3>& verts, const std::vector<Eigen::Vector4i>& faces, double merge_tolerance,
                      const std::vector<std::array<int, 2>>& lines) {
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
  for (const auto& l : lines) {
    const int a = renum[static_cast<size_t>(map[static_cast<size_t>(l[0])])], b = renum[static_cast<size_t>(map[static_cast<size_t>(l[1])])];
    if (a >= 0 && b >= 0 && a != b) out.lines.push_back({a, b});
  }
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
  std::vector<std::array<int, 2>> lines;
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
      const unsigned* k = face.mIndices;
      auto at = [&](unsigned i) { return base + static_cast<int>(k[i]); };
      if (face.mNumIndices == 2) lines.push_back({at(0), at(1)});
      if (face.mNumIndices < 3) continue;  // points and lines are no panels
      if (face.mNumIndices == 3) faces.emplace_back(at(0), at(1), at(2), at(2));
      else if (face.mNumIndices == 4) faces.emplace_back(at(0), at(1), at(2), at(3));
      else
        for (unsigned i = 1; i + 1 < face.mNumIndices; ++i) faces.emplace_back(at(0), at(i), at(i + 1), at(i + 1));
    }
  }
  if (faces.empty()) throw MeshFileError(file.string() + ": no faces in the mesh file");
  return merged_mesh(verts, faces, merge_tolerance, lines);
}

ObjImport read_msh(const std::filesystem::path& file, double merge_tolerance) {
  if (!std::filesystem::exists(file)) throw MeshFileError(file.string() + ": cannot open mesh file");
  // Gmsh's API is one global state: one reader at a time, initialised and finalised around it.
  static std::mutex gmsh_lock;
  const std::lock_guard<std::mutex> hold(gmsh_lock);
  std::vector<Vec3> verts;
  std::vector<Eigen::Vector4i> faces;
  std::vector<std::array<int, 2>> lines;
  std::string error;
  gmsh::initialize(0, nullptr, false);
  try {
    gmsh::option::setNumber("General.Terminal", 0);
    gmsh::option::setNumber("General.AbortOnError", 3);  // errors as exceptions
    gmsh::open(file.string());
    std::vector<std::size_t> tags;
    std::vector<double> xyz, param;
    gmsh::model::mesh::getNodes(tags, xyz, param, -1, -1, false, false);
    std::unordered_map<std::size_t, int> index;
    for (size_t i = 0; i < tags.size(); ++i) {
      const Vec3 p(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
      if (!p.allFinite()) throw std::runtime_error("node " + std::to_string(tags[i]) + " has a coordinate that is not a finite number");
      index[tags[i]] = static_cast<int>(verts.size());
      verts.push_back(p);
    }
    std::vector<int> types;
    std::vector<std::vector<std::size_t>> elements, nodes;
    gmsh::model::mesh::getElements(types, elements, nodes, 2, -1);
    for (size_t t = 0; t < types.size(); ++t) {
      const int corners = types[t] == 2 ? 3 : types[t] == 3 ? 4 : 0;  // 3-node triangles, 4-node quadrangles
      if (corners == 0)
        throw std::runtime_error("surface elements of Gmsh type " + std::to_string(types[t]) +
                                 ": only 3-node triangles and 4-node quadrangles are panels");
      for (size_t e = 0; e + corners <= nodes[t].size(); e += static_cast<size_t>(corners)) {
        int k[4];
        for (int c = 0; c < corners; ++c) k[c] = index.at(nodes[t][e + static_cast<size_t>(c)]);
        faces.emplace_back(k[0], k[1], k[2], corners == 4 ? k[3] : k[2]);
      }
    }
    gmsh::model::mesh::getElements(types, elements, nodes, 1, -1);
    for (size_t t = 0; t < types.size(); ++t)
      if (types[t] == 1)  // 2-node lines
        for (size_t e = 0; e + 2 <= nodes[t].size(); e += 2) lines.push_back({index.at(nodes[t][e]), index.at(nodes[t][e + 1])});
  } catch (const std::exception& e) {
    error = e.what();
  } catch (...) {
    error = "Gmsh could not read it";
  }
  gmsh::finalize();
  if (!error.empty()) throw MeshFileError(file.string() + ": " + error);
  if (faces.empty()) throw MeshFileError(file.string() + ": no surface elements (triangles or quadrangles) in the mesh file");
  return merged_mesh(verts, faces, merge_tolerance, lines);
}

ObjImport read_mesh(const std::filesystem::path& file, double merge_tolerance) {
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".obj") return read_obj(file, merge_tolerance);
  if (ext == ".msh") return read_msh(file, merge_tolerance);
  return read_mesh_library(file, merge_tolerance);
}

}  // namespace fastwake
