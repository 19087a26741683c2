#pragma once
// The contact tests' 30 s runs in the shared real meshes (../shared/data/meshes), as scene YAML and input rows
// (t, bx, by, bz, insertion_speed; no header line): the tests and bench_scenario run the same ones.
#include <cmath>
#include <numbers>
#include <string>

namespace mcrsim::test {

// An aortic-arch preset pushed into the shared aorta (J2-Naviworks.stl, in mm, normals flipped to face the
// lumen) from the reference simulator's entry, (-75, -1, -20) mm heading (0.707, 0, 0.707): 2 cm inserted
// (straight) at the start, then 1 cm/s with no field.
inline std::string shared_aorta_scene(const std::string& mesh, const std::string& preset) {
  return R"(
instrument:
  preset: )" +
         preset + R"(
  base: {position: [-0.075, -0.001, -0.020], orientation: [0, -0.3826834323650898, 0, 0.9238795325112867]}
  insertion: 0.02
environment:
  - {mesh: )" +
         mesh + ", scale: 0.001, flip_normals: true}\n";
}
inline std::string shared_aorta_inputs() { return "0,0,0,0,0.01\n"; }

// The validation instrument in the shared planar phantom (flat_model_circles.stl, z from 0 to 4 mm as stored,
// shifted down 2 mm and closed by the generated plate's floor and lid), inserted from (-40, 10) mm heading +x.
inline std::string shared_planar_scene(const std::string& mesh) {
  return R"(
instrument:
  preset: validation
  base: {position: [-0.040, 0.010, 0.0], orientation: [0, 0, 0, 1]}
  insertion: 0.02
environment:
  - {anatomy: planar_calibration}
  - {mesh: )" +
         mesh + ", scale: 0.001, pose: {position: [0, 0, -0.002], orientation: [0, 0, 0, 1]}}\n";
}
// 20 mT sweeping +-60 deg in the plane at 0.1 Hz for 30 s, insertion at 4 mm/s.
inline std::string shared_planar_inputs() {
  std::string rows;
  for (int k = 0; k <= 300; ++k) {
    const double t = 0.1 * k;
    const double angle = (60.0 * std::numbers::pi / 180.0) * std::sin(2.0 * std::numbers::pi * 0.1 * t);
    rows += std::to_string(t) + "," + std::to_string(0.02 * std::cos(angle)) + "," +
            std::to_string(0.02 * std::sin(angle)) + ",0,0.004\n";
  }
  return rows;
}

}  // namespace mcrsim::test
