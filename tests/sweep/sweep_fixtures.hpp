#pragma once
// Small scenes written into a fresh folder per test.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "../temp_folder.hpp"

namespace mcrsim::test {

inline std::filesystem::path fresh_dir(const std::string& tag) {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  return fresh_folder("sweep_" + std::string(info->test_suite_name()) + "_" + info->name() + tag);
}

inline std::filesystem::path write_file(const std::filesystem::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  return path;
}

inline std::string read_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A stiff proximal tube (20 mm, 600 MPa) and a soft distal tube (34 mm, 40 MPa) clamped at the origin along
// +x, one tip magnet (Table I's ring magnet), a uniform field along +y and strong mass damping so that the
// rod settles within 2 s.
inline const char* kCantileverScene = R"(name: sweep-cantilever
time_step: 0.02
duration: 2.0
gravity: [0, 0, 0]
emns: {type: uniform, field: [0.0, 0.02, 0.0]}
instrument:
  base: {position: [0, 0, 0], orientation: [0, 0, 0, 1]}
  damping: {rayleigh_stiffness: 0.01, rayleigh_mass: 20.0}
  segments:
    - {length: 0.02, outer_diameter: 1.0e-3, inner_diameter: 0.8e-3, young_modulus: 600e6, elements: 4}
    - {length: 0.034, outer_diameter: 1.0e-3, inner_diameter: 0.8e-3, young_modulus: 40e6, node_density: 400}
  magnets:
    - {at: 0.0, length: 4e-3, outer_diameter: 1.33e-3, inner_diameter: 0.86e-3, remanence: 1.45}
)";

}  // namespace mcrsim::test
