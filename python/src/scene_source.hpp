#pragma once
// Where a Python-side simulation's scene comes from: the YAML text of a file or of a dict, its label in error
// messages, and the folder its relative paths are resolved against. Kept as text so that every simulation
// (each environment of a batch, each episode with new parameters) parses its own Scene and so owns its eMNS.
#include <filesystem>
#include <memory>
#include <string>

#include "mcrsim/anatomy/anatomy.hpp"
#include "mcrsim/scene/scene.hpp"

namespace mcrsim::python {

struct SceneSource {
  std::string text;   // YAML
  std::string label;  // the file name, or "scene dict"
  std::filesystem::path base_dir;

  // Reads a scene file; errors are those of load_scene (missing file, bad YAML, bad keys).
  static SceneSource from_file(const std::filesystem::path& path);
};

// A fresh Scene from the source, every key checked by parse_scene (InputError as for the CLI).
Scene parse(const SceneSource& source);

// The generated anatomy of that name (variant k of its dimensions, anatomy/dimensions.hpp; 0: the nominal one),
// made once per process and shared (read-only) by every simulation.
std::shared_ptr<const anatomy::Anatomy> shared_anatomy(const std::string& name, int variant = 0);

}  // namespace mcrsim::python
