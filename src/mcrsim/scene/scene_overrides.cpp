#include "mcrsim/scene/scene_overrides.hpp"

#include <fstream>
#include <sstream>

#include "mcrsim/core/error.hpp"

namespace mcrsim {

namespace {

std::string step_text(const std::vector<KeyPathStep>& steps, std::size_t count) {
  std::string text;
  for (std::size_t i = 0; i < count; ++i) {
    if (steps[i].is_index()) {
      text += '[';
      text += std::to_string(steps[i].index);
      text += ']';
    } else {
      if (!text.empty()) text += ".";
      text += steps[i].key;
    }
  }
  return text;
}

bool is_key_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
}

}  // namespace

std::vector<KeyPathStep> parse_key_path(const std::string& path, const std::string& source) {
  const auto bad = [&](const std::string& why) -> InputError {
    return InputError(source, path, "expected a key path like instrument.segments[1].length (" + why + ")");
  };
  std::vector<KeyPathStep> steps;
  std::size_t i = 0;
  bool need_key = true;
  while (i < path.size()) {
    const char c = path[i];
    if (c == '[') {
      if (steps.empty()) throw bad("it cannot start with an index");
      const std::size_t close = path.find(']', i);
      if (close == std::string::npos || close == i + 1) throw bad("an index needs digits in [ ]");
      std::size_t index = 0;
      for (std::size_t k = i + 1; k < close; ++k) {
        if (path[k] < '0' || path[k] > '9') throw bad("an index is a non-negative integer");
        index = 10 * index + static_cast<std::size_t>(path[k] - '0');
      }
      steps.push_back({"", index});
      i = close + 1;
      need_key = false;
    } else if (c == '.') {
      if (need_key) throw bad("empty key");
      need_key = true;
      ++i;
    } else if (is_key_char(c)) {
      if (!need_key) throw bad("a '.' must separate keys");
      std::size_t end = i;
      while (end < path.size() && is_key_char(path[end])) ++end;
      steps.push_back({path.substr(i, end - i), 0});
      i = end;
      need_key = false;
    } else {
      throw bad(std::string("unexpected character '") + c + "'");
    }
  }
  if (steps.empty() || need_key) throw bad("it is empty or ends with '.'");
  return steps;
}

void apply_override(YAML::Node& root, const SceneOverride& o, const std::string& file) {
  const std::vector<KeyPathStep> steps = parse_key_path(o.path, "--set " + o.path);
  YAML::Node value;
  try {
    value = YAML::Load(o.value);
  } catch (const YAML::Exception& e) {
    throw InputError("--set " + o.path, o.path, "expected a YAML value, got '" + o.value + "': " + e.what());
  }
  if (!value.IsDefined() || value.IsNull()) {
    throw InputError("--set " + o.path, o.path, "expected a value after '=', got nothing");
  }

  // Walk with reset(): assigning one yaml-cpp Node to another would overwrite the tree instead of moving.
  YAML::Node node;
  node.reset(root);
  for (std::size_t s = 0; s < steps.size(); ++s) {
    const KeyPathStep& step = steps[s];
    const std::string here = step_text(steps, s + 1);
    const std::string parent = s == 0 ? std::string("the top level") : step_text(steps, s);
    YAML::Node child;
    if (step.is_index()) {
      if (!node.IsSequence()) {
        throw InputError(file, here, "expected " + parent + " to be a list to index it, but it is not a list");
      }
      if (step.index >= node.size()) {
        throw InputError(file, here,
                         "expected an index below " + std::to_string(node.size()) + " (" + parent + " has " +
                             std::to_string(node.size()) + " elements)");
      }
      child.reset(node[step.index]);
    } else {
      if (!node.IsMap())
        throw InputError(file, here, "expected " + parent + " to be a map with key '" + step.key + "'");
      if (!node[step.key]) {
        std::vector<std::string> keys;
        for (const auto& kv : node) keys.push_back(kv.first.as<std::string>());
        const std::string hint = closest_match(step.key, keys);
        std::string expected = "expected a key that exists in the scene (--set changes keys, it does not add them)";
        if (!hint.empty()) expected += "; did you mean '" + step_text(steps, s) + (s == 0 ? "" : ".") + hint + "'?";
        throw InputError(file, here, expected);
      }
      child.reset(node[step.key]);
    }
    node.reset(child);
  }
  // `node` now refers to the element inside the tree; assignment replaces it in place.
  node = value;
}

Scene load_scene_with_overrides(const std::filesystem::path& path, const std::vector<SceneOverride>& overrides) {
  const std::string file = path.string();
  YamlReader reader = YamlReader::load_file(file);
  YAML::Node root;
  root.reset(reader.node());
  for (const SceneOverride& o : overrides) apply_override(root, o, file);
  return parse_scene(YamlReader(root, file, ""), path.parent_path());
}

}  // namespace mcrsim
