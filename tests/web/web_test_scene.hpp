#pragma once
// A small scene for the server's tests: a two-segment instrument with one magnet pushed by an advancer into
// free space under a uniform field (fast to step, and every part of a session is exercised).
#include <filesystem>
#include <fstream>
#include <string>

#include "temp_folder.hpp"

namespace mcrsim::test {

inline std::filesystem::path web_test_scene(const std::string& folder) {
  const std::filesystem::path dir = fresh_folder(folder);
  std::ofstream(dir / "free_insertion.yaml") << R"(name: web-test-free-insertion
time_step: 0.02
emns: {type: uniform, field: [0, 0.01, 0]}
instrument:
  insertion: 0.05
  segments:
    - {length: 0.1,  outer_diameter: 1.0e-3, inner_diameter: 0.8e-3, young_modulus: 600e6, elements: 10}
    - {length: 0.03, outer_diameter: 1.0e-3, inner_diameter: 0.8e-3, young_modulus: 40e6, elements: 5}
  magnets:
    - {at: 0.0, length: 4e-3, outer_diameter: 1.33e-3, inner_diameter: 0.86e-3, remanence: 1.45}
)";
  std::ofstream(dir / "clamped.yaml") << R"(name: web-test-clamped
time_step: 0.02
emns: {type: uniform, field: [0, 0, 0.02]}
instrument:
  segments:
    - {length: 0.05, outer_diameter: 1.0e-3, inner_diameter: 0.8e-3, young_modulus: 40e6, elements: 6}
  magnets:
    - {at: 0.0, length: 4e-3, outer_diameter: 1.33e-3, inner_diameter: 0.86e-3, remanence: 1.45}
)";
  return dir;
}

}  // namespace mcrsim::test
