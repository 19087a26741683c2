#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iostream>
#include <limits>
#include <numbers>

#include "contact/mesh_fixtures.hpp"
#include "mcrsim/contact/aabb_tree.hpp"
#include "mcrsim/contact/mesh_check.hpp"
#include "mcrsim/contact/mesh_io.hpp"
#include "mcrsim/core/error.hpp"

namespace mcrsim {
namespace {

using test::TempDir;

Aabb bounds_of(const TriangleMesh& m) {
  Aabb b;
  for (const auto& v : m.vertices) b.grow(v);
  return b;
}

// A 10 mm cube in millimetres, as a CAD export would write it.
TriangleMesh cube_mm() { return test::make_box(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(10, 10, 10)); }

void expect_cube_in_metres(const LoadedMesh& loaded) {
  EXPECT_EQ(loaded.mesh.vertices.size(), 8u);
  EXPECT_EQ(loaded.mesh.triangles.size(), 12u);
  EXPECT_TRUE(loaded.report.closed());
  EXPECT_EQ(loaded.report.inconsistent_edges, 0u);
  EXPECT_NEAR(test::signed_volume(loaded.mesh), 1e-6, 1e-15);  // (10 mm)^3, normals outward
}

TEST(MeshIo, BinaryStlIsScaledAndMerged) {
  TempDir dir;
  test::write_binary_stl(dir.path() / "cube.stl", cube_mm());
  MeshPlacement placement;
  placement.scale = 1e-3;
  const LoadedMesh loaded = load_mesh(dir.path() / "cube.stl", placement);
  expect_cube_in_metres(loaded);
  // STL repeats every corner: 36 records for 8 distinct vertices.
  EXPECT_EQ(loaded.report.vertex_records, 36u);
  EXPECT_EQ(loaded.report.duplicate_vertices, 28u);
  EXPECT_EQ(loaded.report.near_duplicate_vertices, 0u);
}

TEST(MeshIo, AsciiStlAndObjGiveTheSameCube) {
  TempDir dir;
  test::write_ascii_stl(dir.path() / "cube_ascii.STL", cube_mm());
  test::write_obj(dir.path() / "cube.obj", cube_mm());
  MeshPlacement placement;
  placement.scale = 1e-3;
  expect_cube_in_metres(load_mesh(dir.path() / "cube_ascii.STL", placement));
  const LoadedMesh obj = load_mesh(dir.path() / "cube.obj", placement);
  expect_cube_in_metres(obj);
}

TEST(MeshIo, PoseRotatesThenTranslatesTheScaledMesh) {
  TempDir dir;
  test::write_binary_stl(dir.path() / "cube.stl", cube_mm());
  // 90 degrees about z: (x, y) -> (-y, x); then shift by 1 m in x.
  const double s = std::sin(std::numbers::pi / 4.0), c = std::cos(std::numbers::pi / 4.0);
  const MeshPlacement placement = make_placement(1e-3, Eigen::Vector3d(1, 0, 0), Eigen::Vector4d(0, 0, s, c), false);
  const LoadedMesh loaded = load_mesh(dir.path() / "cube.stl", placement);
  const Aabb b = bounds_of(loaded.mesh);
  EXPECT_TRUE(b.lower.isApprox(Eigen::Vector3d(1.0 - 0.01, 0, 0), 1e-12)) << b.lower.transpose();
  EXPECT_TRUE(b.upper.isApprox(Eigen::Vector3d(1.0, 0.01, 0.01), 1e-12)) << b.upper.transpose();
  EXPECT_NEAR(test::signed_volume(loaded.mesh), 1e-6, 1e-15);  // a rotation keeps the orientation
}

TEST(MeshIo, FlipNormalsReversesOrientation) {
  TempDir dir;
  test::write_binary_stl(dir.path() / "cube.stl", cube_mm());
  MeshPlacement placement;
  placement.scale = 1e-3;
  placement.flip_normals = true;
  const LoadedMesh loaded = load_mesh(dir.path() / "cube.stl", placement);
  EXPECT_NEAR(test::signed_volume(loaded.mesh), -1e-6, 1e-15);
  EXPECT_EQ(loaded.report.inconsistent_edges, 0u);
}

TEST(MeshCheck, OpenTubeReportsBothEndsAsBoundaryLoops) {
  TempDir dir;
  test::write_binary_stl(dir.path() / "tube.stl", test::make_tube(2.0, 30.0, 24, 5));
  const LoadedMesh loaded = load_mesh(dir.path() / "tube.stl");
  EXPECT_EQ(loaded.report.boundary_edges, 48u);
  EXPECT_EQ(loaded.report.boundary_loops, 2u);
  EXPECT_EQ(loaded.report.non_manifold_edges, 0u);
  EXPECT_EQ(loaded.mesh.triangles.size(), 240u);  // open ends are kept, not rejected
}

TEST(MeshCheck, NonManifoldDegenerateAndNearDuplicatesAreCountedAndSurvived) {
  TriangleMesh m;
  m.vertices = {{0, 0, 0},
                {1, 0, 0},
                {0, 1, 0},
                {0, -1, 0},
                {0, 0, 1},
                {2, 0, 0},
                {3, 0, 0},               // with vertex 1: a zero-area triangle
                {1 + 1e-13, 1e-13, 0}};  // a near copy of vertex 1
  m.triangles = {{0, 1, 2},
                 {1, 0, 3},
                 {0, 1, 4},  // edge 0-1 shared by three triangles
                 {1, 5, 6},  // collinear: degenerate
                 {7, 2, 5}};
  const LoadedMesh loaded = place_mesh(m, MeshPlacement{}, "generated");
  EXPECT_EQ(loaded.report.non_manifold_edges, 1u);
  EXPECT_EQ(loaded.report.degenerate_triangles, 1u);
  EXPECT_EQ(loaded.report.near_duplicate_vertices, 1u);
  EXPECT_EQ(loaded.report.duplicate_vertices, 1u);
  EXPECT_EQ(loaded.mesh.triangles.size(), 4u);  // the degenerate one is dropped from contact
  for (const auto& t : loaded.mesh.triangles)
    for (int k = 0; k < 3; ++k) EXPECT_LT(static_cast<std::size_t>(t[k]), loaded.mesh.vertices.size());
  EXPECT_NE(loaded.report.summary().find("1 non-manifold edges"), std::string::npos);
}

TEST(MeshIo, SeveralMeshesAppendIntoOneSurface) {
  TempDir dir;
  test::write_binary_stl(dir.path() / "a.stl", cube_mm());
  test::write_obj(dir.path() / "b.obj", cube_mm());
  MeshPlacement first;
  first.scale = 1e-3;
  MeshPlacement second = first;
  second.position = Eigen::Vector3d(0.05, 0, 0);
  TriangleMesh scene;
  append_mesh(scene, load_mesh(dir.path() / "a.stl", first).mesh);
  append_mesh(scene, load_mesh(dir.path() / "b.obj", second).mesh);
  EXPECT_EQ(scene.vertices.size(), 16u);
  EXPECT_EQ(scene.triangles.size(), 24u);
  const MeshReport report = check_mesh(scene);
  EXPECT_TRUE(report.closed());
  EXPECT_NEAR(test::signed_volume(scene), 2e-6, 1e-15);
}

void expect_input_error_naming(const std::filesystem::path& file, const MeshPlacement& placement = {}) {
  try {
    load_mesh(file, placement);
    ADD_FAILURE() << "no error for " << file;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), file.string());
    EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
  }
}

TEST(MeshIo, NanEmptyMissingAndUnknownFilesAreInputErrors) {
  TempDir dir;
  {
    std::ofstream nan_file(dir.path() / "nan.stl");
    nan_file << "solid bad\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 0\n"
                "   vertex nan 1 0\n  endloop\n endfacet\nendsolid bad\n";
  }
  expect_input_error_naming(dir.path() / "nan.stl");
  test::write_binary_stl(dir.path() / "empty.stl", TriangleMesh{});
  expect_input_error_naming(dir.path() / "empty.stl");
  {
    std::ofstream obj(dir.path() / "points.obj");
    obj << "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  }
  expect_input_error_naming(dir.path() / "points.obj");
  expect_input_error_naming(dir.path() / "missing.stl");
  test::write_binary_stl(dir.path() / "cube.ply", cube_mm());
  expect_input_error_naming(dir.path() / "cube.ply");
  test::write_binary_stl(dir.path() / "cube.stl", cube_mm());
  MeshPlacement bad;
  bad.scale = -1.0;
  expect_input_error_naming(dir.path() / "cube.stl", bad);
}

TEST(MeshIo, NanInGeneratedMeshIsRejected) {
  TriangleMesh m = cube_mm();
  m.vertices[3].y() = std::numeric_limits<double>::quiet_NaN();
  try {
    place_mesh(m, MeshPlacement{}, "generated.stl");
    ADD_FAILURE() << "NaN accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "generated.stl");
    EXPECT_EQ(e.key(), "vertex 3");
  }
}

// The shared meshes against the facts stated in data/meshes/README.md.
TEST(MeshIo, SharedAortaMatchesItsDescription) {
  const auto file = test::shared_mesh("J2-Naviworks.stl");
  if (!std::filesystem::exists(file)) GTEST_SKIP() << "shared mesh not found: " << file;
  MeshPlacement placement;
  placement.scale = 1e-3;
  placement.flip_normals = true;
  const LoadedMesh loaded = load_mesh(file, placement);
  EXPECT_EQ(loaded.report.triangles, 1192u);
  const Aabb b = bounds_of(loaded.mesh);
  EXPECT_NEAR(b.lower.x(), -0.0762, 1e-4);
  EXPECT_NEAR(b.upper.x(), 0.0407, 1e-4);
  EXPECT_NEAR(b.lower.y(), -0.0368, 1e-4);
  EXPECT_NEAR(b.upper.y(), 0.0436, 1e-4);
  EXPECT_NEAR(b.lower.z(), -0.0293, 1e-4);
  EXPECT_NEAR(b.upper.z(), 0.3686, 1e-4);
  EXPECT_GE(loaded.report.boundary_loops, 2u);                          // the vessel ends are open
  EXPECT_GT(loaded.report.duplicate_vertices, loaded.report.vertices);  // STL repeats corners
  RecordProperty("report", loaded.report.summary());
  std::cout << "aorta: " << loaded.report.summary() << "\n";
}

TEST(MeshIo, SharedPlanarPhantomMatchesItsDescription) {
  const auto file = test::shared_mesh("flat_model_circles.stl");
  if (!std::filesystem::exists(file)) GTEST_SKIP() << "shared mesh not found: " << file;
  MeshPlacement placement;
  placement.scale = 1e-3;
  const LoadedMesh loaded = load_mesh(file, placement);
  EXPECT_EQ(loaded.report.triangles, 2816u);
  const Aabb b = bounds_of(loaded.mesh);
  EXPECT_NEAR(b.lower.x(), -0.1, 1e-6);
  EXPECT_NEAR(b.upper.x(), 0.1, 1e-6);
  EXPECT_NEAR(b.lower.y(), -0.1, 1e-6);
  EXPECT_NEAR(b.upper.y(), 0.1, 1e-6);
  EXPECT_NEAR(b.lower.z(), 0.0, 1e-6);
  EXPECT_NEAR(b.upper.z(), 0.004, 1e-6);
  std::cout << "planar phantom: " << loaded.report.summary() << "\n";
}

}  // namespace
}  // namespace mcrsim
