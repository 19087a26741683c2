// Meshes that cannot silently fail: on load, a mesh whose normals point out of the free space the entry lies
// in is an error naming flip_normals, a mesh of implausible size one naming scale, an entry far from the
// meshes or inside a wall one naming the pose; open boundaries are reported.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "contact/mesh_fixtures.hpp"
#include "mcrsim/core/error.hpp"
#include "mcrsim/scene/environment_check.hpp"
#include "mcrsim/scene/scene.hpp"
#include "temp_folder.hpp"

namespace mcrsim {
namespace {

namespace fs = std::filesystem;

// A 50 mm rod of 1 mm outer diameter, 10 mm inserted from `entry` heading +x, in the mesh file `mesh`.
Scene scene_with(const fs::path& mesh, const std::string& placement, const std::string& entry,
                 const std::string& insertion = "0.01") {
  const fs::path file = test::temp_file("environment_check_scene.yaml");
  std::ofstream(file)
      << "instrument:\n"
         "  base: {position: "
      << entry
      << ", orientation: [0, 0, 0, 1]}\n"
         "  insertion: "
      << insertion
      << "\n"
         "  segments:\n"
         "    - {length: 0.05, outer_diameter: 1.0e-3, inner_diameter: 0, young_modulus: 1e8, elements: 10}\n"
         "environment:\n"
         "  - {mesh: "
      << mesh.string() << placement << "}\n";
  return load_scene(file);
}

// The key of the InputError the environment check throws, or "" when it accepts the scene.
std::string rejected_key(const Scene& scene) {
  try {
    checked_environment_mesh(scene, scene.instrument.base, *scene.instrument.insertion, 0.5e-3);
  } catch (const InputError& e) {
    return e.key();
  }
  return "";
}

// A closed box 100 x 20 x 20 mm around the origin: a vessel whose free space is its inside.
fs::path box_file(const std::string& name, double unit, bool inward) {
  const fs::path file = test::temp_file(name + ".stl");
  test::write_binary_stl(file, test::make_box(Eigen::Vector3d(-0.05, -0.01, -0.01) / unit,
                                              Eigen::Vector3d(0.05, 0.01, 0.01) / unit, inward));
  return file;
}

TEST(EnvironmentCheck, AcceptsAnEntryInTheLumenWithNormalsIntoIt) {
  EXPECT_EQ(rejected_key(scene_with(box_file("inward", 1.0, true), "", "[-0.03, 0, 0]")), "");
  // Normals outward as stored, flipped on load.
  EXPECT_EQ(rejected_key(scene_with(box_file("outward", 1.0, false), ", flip_normals: true", "[-0.03, 0, 0]")), "");
}

TEST(EnvironmentCheck, NormalsOutOfTheLumenNameFlipNormals) {
  EXPECT_EQ(rejected_key(scene_with(box_file("outward", 1.0, false), "", "[-0.03, 0, 0]")),
            "environment[0].flip_normals");
  EXPECT_EQ(rejected_key(scene_with(box_file("inward", 1.0, true), ", flip_normals: true", "[-0.03, 0, 0]")),
            "environment[0].flip_normals");
  // An open tube (no caps) whose normals point out of its lumen: its winding number
  // inside is near 1 although both ends are open.
  const fs::path tube = test::temp_file("tube.stl");
  test::write_binary_stl(tube, test::make_tube(0.005, 0.1, 24, 20));
  const std::string inside = "[0, 0, 0.05]";
  const auto along_z = [&](const std::string& placement) {
    Scene s = scene_with(tube, placement, inside);
    s.instrument.base.orientation =
        Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitZ());
    return rejected_key(s);
  };
  EXPECT_EQ(along_z(""), "");
  EXPECT_EQ(along_z(", flip_normals: true"), "environment[0].flip_normals");
}

TEST(EnvironmentCheck, ImplausibleSizesNameScale) {
  // Millimetres read as metres: a 100 m box.
  EXPECT_EQ(rejected_key(scene_with(box_file("mm", 1e-3, true), "", "[-30, 0, 0]")), "environment[0].scale");
  // Metres scaled as if they were millimetres: a 0.1 mm box, smaller than the instrument.
  EXPECT_EQ(rejected_key(scene_with(box_file("m", 1.0, true), ", scale: 0.001", "[-3e-5, 0, 0]")),
            "environment[0].scale");
  EXPECT_EQ(rejected_key(scene_with(box_file("mm", 1e-3, true), ", scale: 0.001", "[-0.03, 0, 0]")), "");
}

TEST(EnvironmentCheck, AnEntryFarAwayOrInTheWallNamesThePose) {
  EXPECT_EQ(rejected_key(scene_with(box_file("inward", 1.0, true), "", "[1.0, 0, 0]")), "environment[0].pose");
  // 5 mm beside the box (closer than a quarter of its diagonal): outside its closed surface, in the wall side.
  EXPECT_EQ(rejected_key(scene_with(box_file("inward", 1.0, true), "", "[0, 0.015, 0]")), "instrument.base");
}

TEST(EnvironmentCheck, ReportsOpenBoundaries) {
  const fs::path tube = test::temp_file("tube.stl");
  test::write_binary_stl(tube, test::make_tube(0.005, 0.1, 24, 20));
  Scene s = scene_with(tube, "", "[0, 0, 0.05]");
  s.instrument.base.orientation =
      Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitZ());
  const CheckedEnvironment e = checked_environment_mesh(s, s.instrument.base, 0.01, 0.5e-3);
  ASSERT_EQ(e.reports.size(), 1u);
  EXPECT_EQ(e.reports[0].mesh.boundary_loops, 2u);  // the tube's two open ends
  EXPECT_EQ(e.reports[0].mesh.boundary_edges, 48u);
  EXPECT_FALSE(e.reports[0].mesh.closed());
  EXPECT_GT(e.reports[0].entry_signed_distance, 0.004);
}

// The shared aorta (millimetres, normals outward as stored) from the reference simulator's entry.
class SharedAorta : public ::testing::Test {
 protected:
  void SetUp() override {
    mesh_ = fs::path(MCRSIM_SHARED_DIR) / "data/meshes/J2-Naviworks.stl";
    if (!fs::exists(mesh_)) GTEST_SKIP() << "needs " << mesh_ << " (../shared is absent)";
  }
  std::string key(const std::string& placement) {
    // 2 cm inserted at the start, as in the contact tests' runs in this mesh: the entry itself is at its open inlet.
    Scene s = scene_with(mesh_, placement, "[-0.075, -0.001, -0.020]", "0.02");
    s.instrument.base.orientation = Eigen::Quaterniond(0.9238795325112867, 0, -0.3826834323650898, 0);
    return rejected_key(s);
  }
  fs::path mesh_;
};

TEST_F(SharedAorta, NeedsBothScaleAndFlipNormals) {
  EXPECT_EQ(key(", scale: 0.001, flip_normals: true"), "");
  EXPECT_EQ(key(", scale: 0.001"), "environment[0].flip_normals");
  EXPECT_EQ(key(", flip_normals: true"), "environment[0].scale");
  EXPECT_EQ(key(""), "environment[0].scale");
}

}  // namespace
}  // namespace mcrsim
