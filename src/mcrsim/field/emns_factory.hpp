#pragma once
// The eMNS of a scene as plain data (EmnsSpec, read once from the scene's `emns:` section) and the factory
// that builds a live Emns from it. A spec is copyable and may be shared between threads: the actuation model
// in it is immutable; every simulation builds its own Emns, which holds the commanded currents.
#include <filesystem>
#include <memory>
#include <vector>

#include "mcrsim/core/yaml_reader.hpp"
#include "mcrsim/field/actuation.hpp"
#include "mcrsim/field/current_driven_emns.hpp"
#include "mcrsim/field/magnetic_field.hpp"
#include "mcrsim/field/permanent_magnets.hpp"

namespace mcrsim {

struct EmnsSpec {
  enum class Type { uniform, current_driven, permanent };
  Type type = Type::uniform;
  std::shared_ptr<const ActuationModel> model;  // current_driven: the calibration or the coils (immutable)
  EmnsSettings settings;                        // current_driven: pose, control point, limits, saturation
  std::vector<PermanentMagnet> magnets;         // permanent
};

// `emns` is the scene's emns map; relative paths in it are resolved against `scene_dir`.
// The key `field` (initial desired field) belongs to the scene and is read by the caller. Keys by type:
//   uniform:   (none)
//   mpem:      calibration (mag_manip YAML), pose {position, orientation} of the eMNS frame in the world,
//              control: center | magnet, center [x,y,z] (world; default the calibration origin),
//              max_current (A, one number or one per coil), saturation: scale | clip,
//              allocation: pseudo_inverse | minimum_norm, gradient_weight (m)
//   coils:     system: default|eight_coil, or coils: [{position, axis, radius, length, turns, core_gain, max_current}]
//              with an optional workspace [[xmin,xmax],[ymin,ymax],[zmin,zmax]]; then the mpem keys except
//              calibration (max_current overrides the coils' own limits)
//   permanent: magnets: [{pose, moment (A m^2) | remanence (T) and volume (m^3)}]
// Unknown keys are an InputError (finish() is called here).
EmnsSpec read_emns_spec(const YamlReader& emns, const std::filesystem::path& scene_dir);

// A new, uncommanded eMNS of the spec.
std::unique_ptr<Emns> make_emns(const EmnsSpec& spec);
// Both at once: read_emns_spec, then make_emns.
std::unique_ptr<Emns> make_emns(const YamlReader& emns, const std::filesystem::path& scene_dir);

}  // namespace mcrsim
