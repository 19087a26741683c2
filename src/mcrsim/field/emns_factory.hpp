#pragma once
// Builds the eMNS of a scene from its `emns:` section.
#include <filesystem>
#include <memory>

#include "mcrsim/core/yaml_reader.hpp"
#include "mcrsim/field/magnetic_field.hpp"

namespace mcrsim {

// `emns` is the scene's emns map; relative paths in it are resolved against `scene_dir`.
// The key `field` (initial desired field) belongs to the scene and is read by the caller.
std::unique_ptr<Emns> make_emns(const YamlReader& emns, const std::filesystem::path& scene_dir);

}  // namespace mcrsim
