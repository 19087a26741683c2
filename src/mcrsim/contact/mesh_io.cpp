#include "mcrsim/contact/mesh_io.hpp"

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <string>

#include "mcrsim/core/error.hpp"

namespace mcrsim {
namespace {

std::string lower_extension(const std::filesystem::path& file) {
  std::string ext = file.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

void check_placement(const MeshPlacement& placement, const std::string& source) {
  if (!std::isfinite(placement.scale) || placement.scale <= 0.0)
    throw InputError(source, "scale", "a positive finite number (file unit -> m)");
  if (!placement.position.allFinite()) throw InputError(source, "pose.position", "three finite numbers (m)");
  const double qn = placement.orientation.coeffs().norm();
  if (!std::isfinite(qn) || qn < 1e-12)
    throw InputError(source, "pose.orientation", "a non-zero quaternion [qx,qy,qz,qw]");
  if (!std::isfinite(placement.merge_distance) || placement.merge_distance < 0.0)
    throw InputError(source, "merge_distance", "a non-negative distance (m)");
}

}  // namespace

MeshPlacement make_placement(double scale, const Eigen::Vector3d& position, const Eigen::Vector4d& q,
                             bool flip_normals) {
  MeshPlacement p;
  p.scale = scale;
  p.position = position;
  p.orientation = Eigen::Quaterniond(q[3], q[0], q[1], q[2]);  // Eigen's constructor takes w first
  p.flip_normals = flip_normals;
  return p;
}

LoadedMesh place_mesh(const TriangleMesh& in, const MeshPlacement& placement, const std::string& source) {
  check_placement(placement, source);
  if (in.triangles.empty()) throw InputError(source, "triangles", "a mesh with at least one triangle");
  for (std::size_t i = 0; i < in.vertices.size(); ++i)
    if (!in.vertices[i].allFinite())
      throw InputError(source, "vertex " + std::to_string(i), "finite coordinates (found NaN or infinity)");
  for (std::size_t i = 0; i < in.triangles.size(); ++i)
    for (int c = 0; c < 3; ++c)
      if (in.triangles[i][c] < 0 || static_cast<std::size_t>(in.triangles[i][c]) >= in.vertices.size())
        throw InputError(source, "triangle " + std::to_string(i), "vertex indices within the vertex list");

  LoadedMesh out;
  TriangleMesh& m = out.mesh;
  const Eigen::Matrix3d rotation = placement.orientation.normalized().toRotationMatrix();
  m.vertices.reserve(in.vertices.size());
  for (const auto& v : in.vertices) m.vertices.emplace_back(rotation * (placement.scale * v) + placement.position);
  m.triangles = in.triangles;
  if (placement.flip_normals)
    for (auto& t : m.triangles) std::swap(t[1], t[2]);

  out.report.vertex_records = m.vertices.size();
  const MergeCounts merged = merge_duplicate_vertices(m, placement.merge_distance);
  const MeshReport topology = check_mesh(m);
  out.report = topology;
  out.report.vertex_records = in.vertices.size();
  out.report.duplicate_vertices = merged.merged;
  out.report.near_duplicate_vertices = merged.near;
  remove_degenerate_triangles(m);
  if (m.triangles.empty())
    throw InputError(source, "triangles", "at least one triangle with a non-zero area (all are degenerate)");
  merge_duplicate_vertices(m, 0.0);  // drops vertices only degenerate triangles used
  return out;
}

LoadedMesh load_mesh(const std::filesystem::path& file, const MeshPlacement& placement) {
  const std::string source = file.string();
  const std::string ext = lower_extension(file);
  if (ext != ".stl" && ext != ".obj") throw InputError(source, "mesh", "an .stl or .obj file");
  if (!std::filesystem::is_regular_file(file)) throw InputError(source, "mesh", "an existing, readable mesh file");

  Assimp::Importer importer;
  // Only triangulation and flattening of the node hierarchy: merging and cleaning are ours, so
  // that they can be counted and reported.
  const aiScene* scene = importer.ReadFile(source, aiProcess_Triangulate | aiProcess_PreTransformVertices);
  if (scene == nullptr)
    throw InputError(source, "mesh", std::string("a readable STL or OBJ file (") + importer.GetErrorString() + ")");

  TriangleMesh raw;
  for (unsigned mi = 0; mi < scene->mNumMeshes; ++mi) {
    const aiMesh* mesh = scene->mMeshes[mi];
    const int offset = static_cast<int>(raw.vertices.size());
    for (unsigned vi = 0; vi < mesh->mNumVertices; ++vi) {
      const aiVector3D& v = mesh->mVertices[vi];
      raw.vertices.emplace_back(static_cast<double>(v.x), static_cast<double>(v.y), static_cast<double>(v.z));
    }
    for (unsigned fi = 0; fi < mesh->mNumFaces; ++fi) {
      const aiFace& f = mesh->mFaces[fi];
      if (f.mNumIndices != 3) continue;  // points and lines carry no surface
      raw.triangles.emplace_back(offset + static_cast<int>(f.mIndices[0]), offset + static_cast<int>(f.mIndices[1]),
                                 offset + static_cast<int>(f.mIndices[2]));
    }
  }
  return place_mesh(raw, placement, source);
}

void append_mesh(TriangleMesh& scene, const TriangleMesh& part) {
  const int offset = static_cast<int>(scene.vertices.size());
  scene.vertices.insert(scene.vertices.end(), part.vertices.begin(), part.vertices.end());
  for (const auto& t : part.triangles) scene.triangles.emplace_back(t + Eigen::Vector3i::Constant(offset));
}

}  // namespace mcrsim
