#pragma once
// Builds the eMNS of a scene from its `emns:` section.
#include <filesystem>
#include <memory>

#include "mcrsim/core/yaml_reader.hpp"
#include "mcrsim/field/magnetic_field.hpp"

namespace mcrsim {

// `emns` is the scene's emns map; relative paths in it are resolved against `scene_dir`.
// The key `field` (initial desired field) belongs to the scene and is read by the caller. Keys by type:
//   uniform:   (none)
//   mpem:      calibration (mag_manip YAML), pose {position, orientation} of the eMNS frame in the world,
//              control: center | magnet, center [x,y,z] (world; default the calibration origin),
//              max_current (A, one number or one per coil), saturation: scale | clip
//   coils:     system: default, or coils: [{position, axis, radius, length, turns, core_gain, max_current}]
//              with an optional workspace [[xmin,xmax],[ymin,ymax],[zmin,zmax]]; then the mpem keys except
//              calibration (max_current overrides the coils' own limits)
//   permanent: magnets: [{pose, moment (A m^2) | remanence (T) and volume (m^3)}]
// Unknown keys are an InputError (finish() is called here).
std::unique_ptr<Emns> make_emns(const YamlReader& emns, const std::filesystem::path& scene_dir);

}  // namespace mcrsim
