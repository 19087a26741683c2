#pragma once
// Changes to a scene's YAML document before it is checked: `--set instrument.segments[1].length=0.034`.
// A key path names map keys separated by dots and list elements by [i]; it must already exist in the
// scene, so that a typo is an error instead of a silently ignored key.
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <string>
#include <vector>

#include "mcrsim/scene/scene.hpp"

namespace mcrsim {

struct SceneOverride {
  std::string path;   // e.g. "instrument.segments[1].length"
  std::string value;  // YAML text: a scalar ("0.034", "true") or a flow list ("[0, 0.02, 0]")
};

// One step of a key path: a map key or a list index.
struct KeyPathStep {
  std::string key;  // empty for an index step
  std::size_t index = 0;
  bool is_index() const { return key.empty(); }
};

// Splits "a.b[1].c" into steps; a malformed path is an InputError naming `source` (e.g. "--set").
std::vector<KeyPathStep> parse_key_path(const std::string& path, const std::string& source);

// Replaces the node at `o.path` in `root` (a map) by `o.value` parsed as YAML. Errors name `file` and the
// path: a missing key (with a did-you-mean hint among its siblings), an index past the end of a list,
// indexing into something that is not a list or map, a value that is not valid YAML.
void apply_override(YAML::Node& root, const SceneOverride& o, const std::string& file);

// Reads the scene file, applies the overrides in order and checks the result like load_scene.
Scene load_scene_with_overrides(const std::filesystem::path& path, const std::vector<SceneOverride>& overrides);

}  // namespace mcrsim
