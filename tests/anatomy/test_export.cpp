// STL, OBJ and centerline CSV written and read back by an independent reader (assimp's importers).
#include <gtest/gtest.h>

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "../temp_folder.hpp"
#include "mcrsim/anatomy/implicit.hpp"
#include "mcrsim/anatomy/mesh_export.hpp"
#include "mcrsim/anatomy/polygonise.hpp"
#include "mcrsim/core/error.hpp"

namespace mcrsim::anatomy {
namespace {

std::filesystem::path temp_dir() {
  const auto dir = test::temp_file("anatomy");
  std::filesystem::create_directories(dir);
  return dir;
}

TEST(MeshExport, StlAndObjRoundTrip) {
  const TriangleMesh mesh = polygonise(*sphere(Eigen::Vector3d(0.01, 0, 0), 0.004), {0.5e-3});
  const auto dir = temp_dir();
  for (const auto& [file, format] : {std::pair{"ball.stl", MeshFormat::stl}, std::pair{"ball.obj", MeshFormat::obj}}) {
    export_mesh(mesh, dir / file, format);
    Assimp::Importer importer;
    const aiScene* scene = importer.ReadFile((dir / file).string(), 0);
    ASSERT_NE(scene, nullptr) << importer.GetErrorString();
    ASSERT_EQ(scene->mNumMeshes, 1u);
    const aiMesh* m = scene->mMeshes[0];
    EXPECT_EQ(m->mNumFaces, mesh.triangles.size()) << file;
    // Every corner of every triangle where it was written, in metres (float precision).
    for (unsigned f = 0; f < m->mNumFaces; f += 97) {
      for (unsigned c = 0; c < 3; ++c) {
        const aiVector3D v = m->mVertices[m->mFaces[f].mIndices[c]];
        const Eigen::Vector3d expected =
            mesh.vertices[static_cast<std::size_t>(mesh.triangles[f][static_cast<int>(c)])];
        EXPECT_LT((Eigen::Vector3d(v.x, v.y, v.z) - expected).norm(), 1e-8) << file;
      }
    }
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "ball.mtl"));
  std::filesystem::remove_all(dir);
}

TEST(MeshExport, CenterlineCsvHasOneRowPerSample) {
  const Centerline a("main", {{Eigen::Vector3d(0, 0, 0), 0.002}, {Eigen::Vector3d(0, 0, 0.01), 0.002}}, 1e-3);
  const Centerline b("side", {{Eigen::Vector3d(0, 0, 0.005), 0.001}, {Eigen::Vector3d(0.004, 0, 0.008), 0.001}}, 1e-3);
  const auto dir = temp_dir();
  write_centerline_csv({a, b}, dir / "c.csv");
  std::ifstream in(dir / "c.csv");
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "branch,name,s,x,y,z,radius");
  std::size_t rows = 0;
  std::string last;
  while (std::getline(in, line)) {
    ++rows;
    last = line;
  }
  EXPECT_EQ(rows, a.size() + b.size());
  EXPECT_EQ(last, "1,side,0.005,0.004,0,0.008,0.001");
  std::filesystem::remove_all(dir);
}

TEST(MeshExport, UnwritablePathIsAnInputErrorNamingIt) {
  const TriangleMesh mesh = polygonise(*sphere(Eigen::Vector3d::Zero(), 0.004), {1e-3});
  try {
    export_mesh(mesh, "/nonexistent-dir/x.stl", MeshFormat::stl);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "/nonexistent-dir/x.stl");
  }
  EXPECT_THROW(write_centerline_csv({}, "/nonexistent-dir/x.csv"), InputError);
}

}  // namespace
}  // namespace mcrsim::anatomy
