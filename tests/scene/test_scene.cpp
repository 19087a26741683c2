// Scene files: a good scene is read into SI values; every bad one is one InputError naming file, key, expectation.
#include <gtest/gtest.h>

#include <cmath>

#include "mcrsim/core/error.hpp"
#include "mcrsim/scene/scene.hpp"

namespace mcrsim {
namespace {

const char* kGood = R"(
name: validation-free
time_step: 0.02
duration: 20.0
gravity: [0, 0, 0]
contact: {friction: 0.01}
emns:
  type: uniform
  field: [0.0, 0.02, 0.0]
instrument:
  base: {position: [0,0,0], orientation: [0,0,0,1]}
  insertion: 0.11
  damping: {rayleigh_stiffness: 0.02, rayleigh_mass: 0.0}
  segments:
    - {length: 0.5,  outer_diameter: 1.0e-3, inner_diameter: 0.8e-3, young_modulus: 600e6, poisson_ratio: 0.45, density: 1100, elements: 58}
    - {length: 0.11, outer_diameter: 1.0e-3, inner_diameter: 0.8e-3, young_modulus: 40e6, elements: 7}
  magnets:
    - {at: 0.0, length: 4e-3, outer_diameter: 1.33e-3, inner_diameter: 0.86e-3, remanence: 1.45}
solver: {newton_tolerance: 1e-8, max_iterations: 30}
)";

Scene parse(const std::string& text) { return parse_scene(YamlReader::from_string(text, "scene.yaml"), "."); }

std::string error_of(const std::string& text) {
  try {
    parse(text);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

std::string replace(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

TEST(Scene, ReadsTheContractExample) {
  const Scene s = parse(kGood);
  EXPECT_EQ(s.name, "validation-free");
  EXPECT_DOUBLE_EQ(s.time_step, 0.02);
  EXPECT_DOUBLE_EQ(*s.duration, 20.0);
  ASSERT_EQ(s.instrument.segments.size(), 2u);
  EXPECT_EQ(s.instrument.segments[0].elements, 58);
  EXPECT_DOUBLE_EQ(s.instrument.segments[1].young_modulus, 40e6);
  EXPECT_DOUBLE_EQ(s.instrument.segments[1].poisson_ratio, 0.45);  // default
  EXPECT_DOUBLE_EQ(*s.instrument.insertion, 0.11);
  EXPECT_DOUBLE_EQ(s.solver.rayleigh_stiffness, 0.02);
  EXPECT_DOUBLE_EQ(s.solver.newton_tolerance, 1e-8);
  EXPECT_EQ(s.initial_field, Eigen::Vector3d(0, 0.02, 0));
  EXPECT_EQ(s.emns.type, EmnsSpec::Type::uniform);
}

TEST(Scene, NodeDensityGivesTheElementCount) {
  const Scene s = parse(replace(kGood, "young_modulus: 600e6, poisson_ratio: 0.45, density: 1100, elements: 58",
                                "young_modulus: 600e6, node_density: 115"));
  EXPECT_EQ(s.instrument.segments[0].elements, 58);  // 1.15 nodes/cm over 0.5 m, as the paper
}

TEST(Scene, UnknownKeyNamesItWithAHint) {
  const std::string e = error_of(replace(kGood, "young_modulus: 40e6", "youngs_modulus: 40e6"));
  EXPECT_NE(e.find("scene.yaml: instrument.segments[1]"), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean 'young_modulus'"), std::string::npos) << e;
}

TEST(Scene, MillimetresForMetresIsCaught) {
  const std::string e = error_of(replace(kGood, "outer_diameter: 1.0e-3, inner_diameter: 0.8e-3, young_modulus: 40e6",
                                         "outer_diameter: 1.0, inner_diameter: 0.8, young_modulus: 40e6"));
  EXPECT_NE(e.find("instrument.segments[1].outer_diameter"), std::string::npos) << e;
  EXPECT_NE(e.find("metres"), std::string::npos) << e;
}

TEST(Scene, NotANumberIsCaught) {
  const std::string e = error_of(replace(kGood, "remanence: 1.45", "remanence: .nan"));
  EXPECT_NE(e.find("instrument.magnets[0].remanence"), std::string::npos) << e;
  EXPECT_NE(e.find("finite number"), std::string::npos) << e;
}

TEST(Scene, AdvancerForceLimitIsReadAndChecked) {
  EXPECT_FALSE(parse(kGood).instrument.max_advancer_force.has_value());  // no limit unless given
  const Scene s = parse(replace(kGood, "  insertion: 0.11\n", "  insertion: 0.11\n  advancer: {max_force: 0.5}\n"));
  EXPECT_DOUBLE_EQ(*s.instrument.max_advancer_force, 0.5);
  for (const char* bad : {"-0.1", "0", "1000", ".nan"}) {
    const std::string e = error_of(replace(kGood, "  insertion: 0.11\n",
                                           std::string("  insertion: 0.11\n  advancer: {max_force: ") + bad + "}\n"));
    EXPECT_NE(e.find("scene.yaml: instrument.advancer.max_force"), std::string::npos) << bad << ": " << e;
  }
  const std::string e =
      error_of(replace(kGood, "  insertion: 0.11\n", "  insertion: 0.11\n  advancer: {max_forse: 0.5}\n"));
  EXPECT_NE(e.find("did you mean 'max_force'"), std::string::npos) << e;
  // Without an advancer (no insertion: the instrument is clamped) a force limit is a mistake.
  const std::string clamped = error_of(replace(kGood, "  insertion: 0.11\n", "  advancer: {max_force: 0.5}\n"));
  EXPECT_NE(clamped.find("instrument.advancer.max_force"), std::string::npos) << clamped;
  EXPECT_NE(clamped.find("instrument.insertion"), std::string::npos) << clamped;
}

TEST(Scene, MissingKeyAndImpossibleValues) {
  EXPECT_NE(error_of(replace(kGood, "young_modulus: 40e6, ", "")).find("young_modulus: missing required key"),
            std::string::npos);
  EXPECT_NE(error_of(replace(kGood, "inner_diameter: 0.86e-3", "inner_diameter: 1.5e-3")).find("smaller than outer"),
            std::string::npos);
  EXPECT_NE(error_of(replace(kGood, "type: uniform", "type: unifrom")).find("did you mean 'uniform'"),
            std::string::npos);
  EXPECT_NE(error_of(replace(kGood, "orientation: [0,0,0,1]", "orientation: [0,0,1,1]")).find("unit quaternion"),
            std::string::npos);
  EXPECT_NE(error_of("name: [unclosed").find("expected valid YAML"), std::string::npos);
}

}  // namespace
}  // namespace mcrsim
