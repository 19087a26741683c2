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

std::unique_ptr<Emns> make_current_driven(const YamlReader& emns, std::shared_ptr<const ActuationModel> model,
                                          const Eigen::VectorXd& default_limits) {
  EmnsSettings settings;
  settings.pose = emns.pose("pose");
  settings.control =
      emns.choice("control", {"center", "magnet"}, "center") == "magnet" ? ControlPoint::magnet : ControlPoint::center;
  const Eigen::Vector3d default_center = settings.pose.position + settings.pose.orientation * model->workspace_center();
  settings.center = emns.vector3("center", default_center);
  settings.max_current = read_current_limits(emns, model->coil_count(), default_limits);
  // +inf marks a coil without a limit; no limit on any coil means no limits at all.
  if (settings.max_current.size() > 0 && (settings.max_current.array() == std::numeric_limits<double>::infinity()).all()) {
    settings.max_current.resize(0);
  }
  settings.saturation = emns.choice("saturation", {"scale", "clip"}, "scale") == "clip" ? SaturationPolicy::clip
                                                                                        : SaturationPolicy::scale;
  return std::make_unique<CurrentDrivenEmns>(std::move(model), settings);
}

}  // namespace

std::unique_ptr<Emns> make_emns(const YamlReader& emns, const std::filesystem::path& scene_dir) {
  const std::string type = emns.choice("type", {"uniform", "mpem", "coils", "permanent"}, "uniform");
  std::unique_ptr<Emns> out;
  if (type == "uniform") {
    out = std::make_unique<UniformField>();
  } else if (type == "mpem") {
    std::filesystem::path path = emns.string("calibration");
    if (path.is_relative()) path = scene_dir / path;
    auto model = std::make_shared<MpemCalibration>(MpemCalibration::load(path.string()));
    out = make_current_driven(emns, std::move(model), Eigen::VectorXd());
  } else if (type == "coils") {
    std::shared_ptr<CoilSystem> model;
    if (emns.has("system")) {
      emns.choice("system", {"default"}, "default");
      if (emns.has("coils")) emns.fail("coils", "expected either system: default or a coils list, not both");
      model = std::make_shared<CoilSystem>(default_three_coil_system());
    } else {
      model = std::make_shared<CoilSystem>(CoilSystem::read(emns));
    }
    const Eigen::VectorXd limits = model->max_current();
    out = make_current_driven(emns, std::move(model), limits);
  } else {
    out = std::make_unique<PermanentMagnetSystem>(PermanentMagnetSystem::read(emns));
  }
  emns.finish();
  return out;
}

}  // namespace mcrsim
