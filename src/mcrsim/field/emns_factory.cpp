#include "mcrsim/field/emns_factory.hpp"

#include <limits>

#include "mcrsim/field/coils.hpp"
#include "mcrsim/field/current_driven_emns.hpp"
#include "mcrsim/field/mpem.hpp"
#include "mcrsim/field/permanent_magnets.hpp"
#include "mcrsim/field/uniform_field.hpp"

namespace mcrsim {

namespace {

// `max_current`: one limit for every coil, or a list with one per coil; absent keeps `fallback`.
Eigen::VectorXd read_current_limits(const YamlReader& emns, int coils, const Eigen::VectorXd& fallback) {
  if (!emns.has("max_current")) return fallback;
  const Range range{1e-9, std::numeric_limits<double>::infinity(), "a current limit in A > 0"};
  if (emns.node()["max_current"].IsSequence()) {
    const std::vector<double> v = emns.numbers("max_current");
    if (static_cast<int>(v.size()) != coils) {
      emns.fail("max_current", "expected one limit (A) or a list of " + std::to_string(coils) + " limits, got " +
                                   std::to_string(v.size()));
    }
    Eigen::VectorXd limits(coils);
    for (int j = 0; j < coils; ++j) {
      if (!(v[static_cast<std::size_t>(j)] > 0.0)) emns.fail("max_current", "expected current limits in A > 0");
      limits[j] = v[static_cast<std::size_t>(j)];
    }
    return limits;
  }
  return Eigen::VectorXd::Constant(coils, emns.number("max_current", range));
}

EmnsSettings read_settings(const YamlReader& emns, const ActuationModel& model, const Eigen::VectorXd& default_limits) {
  EmnsSettings settings;
  settings.pose = emns.pose("pose");
  settings.control =
      emns.choice("control", {"center", "magnet"}, "center") == "magnet" ? ControlPoint::magnet : ControlPoint::center;
  const Eigen::Vector3d default_center = settings.pose.position + settings.pose.orientation * model.workspace_center();
  settings.center = emns.vector3("center", default_center);
  settings.max_current = read_current_limits(emns, model.coil_count(), default_limits);
  // +inf marks a coil without a limit; no limit on any coil means no limits at all.
  if (settings.max_current.size() > 0 &&
      (settings.max_current.array() == std::numeric_limits<double>::infinity()).all()) {
    settings.max_current.resize(0);
  }
  settings.saturation = emns.choice("saturation", {"scale", "clip"}, "scale") == "clip" ? SaturationPolicy::clip
                                                                                        : SaturationPolicy::scale;
  settings.allocation =
      emns.choice("allocation", {"pseudo_inverse", "minimum_norm"}, "pseudo_inverse") == "minimum_norm"
          ? Allocation::minimum_norm
          : Allocation::pseudo_inverse;
  settings.gradient_weight =
      emns.number("gradient_weight", 0.01, Range{0.0, 10.0, "a weight in m, 0 .. 10 (0.01: 1 T/m counts as 10 mT)"});
  return settings;
}

}  // namespace

EmnsSpec read_emns_spec(const YamlReader& emns, const std::filesystem::path& scene_dir) {
  const std::string type = emns.choice("type", {"uniform", "mpem", "coils", "permanent"}, "uniform");
  EmnsSpec spec;
  if (type == "mpem") {
    std::filesystem::path path = emns.string("calibration");
    if (path.is_relative()) path = scene_dir / path;
    spec.type = EmnsSpec::Type::current_driven;
    spec.model = std::make_shared<const MpemCalibration>(MpemCalibration::load(path.string()));
    spec.settings = read_settings(emns, *spec.model, Eigen::VectorXd());
  } else if (type == "coils") {
    std::shared_ptr<const CoilSystem> coils;
    if (emns.has("system")) {
      const std::string system = emns.choice("system", {"default", "eight_coil"}, "default");
      if (emns.has("coils")) emns.fail("coils", "expected either a built-in system or a coils list, not both");
      coils = std::make_shared<const CoilSystem>(builtin_coil_system(system));
    } else {
      coils = std::make_shared<const CoilSystem>(CoilSystem::read(emns));
    }
    spec.type = EmnsSpec::Type::current_driven;
    spec.settings = read_settings(emns, *coils, coils->max_current());
    spec.model = std::move(coils);
  } else if (type == "permanent") {
    spec.type = EmnsSpec::Type::permanent;
    spec.magnets = PermanentMagnetSystem::read(emns);
  }
  emns.finish();
  return spec;
}

std::unique_ptr<Emns> make_emns(const EmnsSpec& spec) {
  switch (spec.type) {
    case EmnsSpec::Type::current_driven:
      return std::make_unique<CurrentDrivenEmns>(spec.model, spec.settings);
    case EmnsSpec::Type::permanent:
      return std::make_unique<PermanentMagnetSystem>(spec.magnets);
    case EmnsSpec::Type::uniform:
      break;
  }
  return std::make_unique<UniformField>();
}

std::unique_ptr<Emns> make_emns(const YamlReader& emns, const std::filesystem::path& scene_dir) {
  return make_emns(read_emns_spec(emns, scene_dir));
}

}  // namespace mcrsim
