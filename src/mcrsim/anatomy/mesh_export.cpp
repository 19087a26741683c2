#include "mcrsim/anatomy/mesh_export.hpp"

#include <assimp/Exporter.hpp>
#include <assimp/scene.h>
#include <fmt/format.h>

#include <fstream>
#include <memory>

#include "mcrsim/core/error.hpp"

namespace mcrsim::anatomy {
namespace {

// A one-mesh scene in assimp's own structures; aiScene's destructor frees what is allocated here.
std::unique_ptr<aiScene> make_scene(const TriangleMesh& mesh) {
  auto scene = std::make_unique<aiScene>();
  scene->mRootNode = new aiNode("anatomy");
  scene->mRootNode->mNumMeshes = 1;
  scene->mRootNode->mMeshes = new unsigned int[1]{0};
  scene->mNumMaterials = 1;
  scene->mMaterials = new aiMaterial* [1] { new aiMaterial() };
  scene->mNumMeshes = 1;
  scene->mMeshes = new aiMesh* [1] { new aiMesh() };
  aiMesh* m = scene->mMeshes[0];
  m->mMaterialIndex = 0;
  m->mPrimitiveTypes = aiPrimitiveType_TRIANGLE;
  m->mNumVertices = static_cast<unsigned int>(mesh.vertices.size());
  m->mVertices = new aiVector3D[mesh.vertices.size()];
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const auto& v = mesh.vertices[i];
    m->mVertices[i] = aiVector3D(static_cast<ai_real>(v.x()), static_cast<ai_real>(v.y()), static_cast<ai_real>(v.z()));
  }
  m->mNumFaces = static_cast<unsigned int>(mesh.triangles.size());
  m->mFaces = new aiFace[mesh.triangles.size()];
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
    aiFace& f = m->mFaces[i];
    f.mNumIndices = 3;
    f.mIndices = new unsigned int[3];
    for (int c = 0; c < 3; ++c) f.mIndices[c] = static_cast<unsigned int>(mesh.triangles[i][c]);
  }
  return scene;
}

}  // namespace

void export_mesh(const TriangleMesh& mesh, const std::filesystem::path& path, MeshFormat format) {
  const auto scene = make_scene(mesh);
  Assimp::Exporter exporter;
  const char* id = format == MeshFormat::stl ? "stlb" : "objnomtl";
  if (exporter.Export(scene.get(), id, path.string()) != AI_SUCCESS) {
    throw InputError(path.string(), "", std::string("a writable mesh file (") + exporter.GetErrorString() + ")");
  }
}

void write_centerline_csv(const std::vector<Centerline>& centerlines, const std::filesystem::path& path) {
  std::ofstream out(path);
  if (!out) throw InputError(path.string(), "", "a writable CSV file");
  out << "branch,name,s,x,y,z,radius\n";
  for (std::size_t b = 0; b < centerlines.size(); ++b) {
    const Centerline& c = centerlines[b];
    for (std::size_t i = 0; i < c.size(); ++i) {
      const auto& p = c.points()[i];
      out << fmt::format("{},{},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}\n", b, c.name(), c.arc_length()[i], p.x(), p.y(),
                         p.z(), c.radii()[i]);
    }
  }
  if (!out) throw InputError(path.string(), "", "a writable CSV file");
}

}  // namespace mcrsim::anatomy
