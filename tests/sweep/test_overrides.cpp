// --set overrides on the scene's YAML document: nested keys, list indices, YAML values and exact errors.
#include <gtest/gtest.h>

#include "mcrsim/core/error.hpp"
#include "mcrsim/scene/scene_overrides.hpp"
#include "sweep/sweep_fixtures.hpp"

namespace mcrsim {
namespace {

YAML::Node load(const std::string& text) { return YAML::Load(text); }

std::string error_of(YAML::Node& root, const SceneOverride& o) {
  try {
    apply_override(root, o, "scene.yaml");
  } catch (const InputError& e) {
    return std::string(e.what()) + " | key=" + e.key();
  }
  return "";
}

TEST(KeyPath, SplitsKeysAndIndices) {
  const auto steps = parse_key_path("instrument.segments[1].length", "--set");
  ASSERT_EQ(steps.size(), 4u);
  EXPECT_EQ(steps[0].key, "instrument");
  EXPECT_EQ(steps[1].key, "segments");
  EXPECT_TRUE(steps[2].is_index());
  EXPECT_EQ(steps[2].index, 1u);
  EXPECT_EQ(steps[3].key, "length");
  const auto field = parse_key_path("emns.field[2]", "--set");
  ASSERT_EQ(field.size(), 3u);
  EXPECT_EQ(field[2].index, 2u);
  for (const char* bad : {"", ".a", "a.", "a..b", "[0]", "a[x]", "a[]", "a[1", "a b", "a[0]b"}) {
    EXPECT_THROW(parse_key_path(bad, "--set"), InputError) << bad;
  }
}

TEST(Override, ReplacesNestedKeysAndListElements) {
  YAML::Node root = load("a: {b: {c: 1}}\nlist: [{x: 1}, {x: 2}]\nv: [1, 2, 3]\n");
  apply_override(root, {"a.b.c", "2.5"}, "scene.yaml");
  apply_override(root, {"list[1].x", "7e-3"}, "scene.yaml");
  apply_override(root, {"v[2]", "-4"}, "scene.yaml");
  apply_override(root, {"v", "[0, 0.02, 0]"}, "scene.yaml");
  EXPECT_DOUBLE_EQ(root["a"]["b"]["c"].as<double>(), 2.5);
  EXPECT_DOUBLE_EQ(root["list"][1]["x"].as<double>(), 7e-3);
  EXPECT_DOUBLE_EQ(root["list"][0]["x"].as<double>(), 1.0);  // the sibling is untouched
  ASSERT_TRUE(root["v"].IsSequence());
  EXPECT_DOUBLE_EQ(root["v"][1].as<double>(), 0.02);
}

TEST(Override, MissingKeyNamesThePathWithAHint) {
  YAML::Node root = load("instrument: {segments: [{length: 1}, {length: 2}]}\n");
  const std::string e = error_of(root, {"instrument.segments[1].lenght", "3"});
  EXPECT_NE(e.find("scene.yaml"), std::string::npos) << e;
  EXPECT_NE(e.find("key=instrument.segments[1].lenght"), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean 'instrument.segments[1].length'"), std::string::npos) << e;
  const std::string top = error_of(root, {"instrumnet.segments[0].length", "3"});
  EXPECT_NE(top.find("did you mean 'instrument'"), std::string::npos) << top;
}

TEST(Override, BadIndicesAndShapesAreErrors) {
  YAML::Node root = load("instrument: {segments: [{length: 1}, {length: 2}]}\nname: x\n");
  const std::string past = error_of(root, {"instrument.segments[2].length", "3"});
  EXPECT_NE(past.find("expected an index below 2"), std::string::npos) << past;
  EXPECT_NE(past.find("key=instrument.segments[2]"), std::string::npos) << past;
  EXPECT_NE(error_of(root, {"instrument[0]", "3"}).find("to be a list"), std::string::npos);
  EXPECT_NE(error_of(root, {"name.first", "3"}).find("to be a map"), std::string::npos);
  EXPECT_NE(error_of(root, {"name", ""}).find("got nothing"), std::string::npos);
  EXPECT_NE(error_of(root, {"name", "[1, 2"}).find("expected a YAML value"), std::string::npos);
}

TEST(Override, TheSceneIsCheckedAfterTheOverride) {
  const auto dir = test::fresh_dir("");
  const auto scene_file = test::write_file(dir / "scene.yaml", test::kCantileverScene);
  const Scene scene = load_scene_with_overrides(
      scene_file, {{"instrument.segments[1].length", "0.054"}, {"emns.field", "[0.02, 0, 0]"}, {"time_step", "0.01"}});
  ASSERT_EQ(scene.instrument.segments.size(), 2u);
  EXPECT_DOUBLE_EQ(scene.instrument.segments[1].length, 0.054);
  EXPECT_EQ(scene.instrument.segments[1].elements, 22);  // node_density 400 per metre over 54 mm
  EXPECT_DOUBLE_EQ(scene.initial_field.x(), 0.02);
  EXPECT_DOUBLE_EQ(scene.time_step, 0.01);
  try {
    load_scene_with_overrides(scene_file, {{"instrument.segments[1].length", "34"}});  // millimetres by mistake
    FAIL() << "a 34 m segment was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "instrument.segments[1].length");
    EXPECT_EQ(e.file(), scene_file.string());
  }
}

}  // namespace
}  // namespace mcrsim
