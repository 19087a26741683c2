#pragma once
// External permanent magnets as point dipoles (emns.type: permanent), for permanent-magnet navigation systems.
// The magnets stay where the scene puts them: a command does not move them.
#include <vector>

#include "mcrsim/core/yaml_reader.hpp"
#include "mcrsim/field/magnetic_field.hpp"

namespace mcrsim {

struct PermanentMagnet {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // world, m
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();    // world, A m^2
};

class PermanentMagnetSystem final : public Emns {
 public:
  explicit PermanentMagnetSystem(std::vector<PermanentMagnet> magnets) : magnets_(std::move(magnets)) {}
  // `magnets:` list of {pose, moment (A m^2) | remanence (T) and volume (m^3)}; the moment points along the
  // magnet's local z axis. finish() is the caller's.
  static std::vector<PermanentMagnet> read(const YamlReader& reader);

  // Closed-form field, gradient and gradient derivative.
  FieldSample sample(const Eigen::Vector3d& p, bool with_gradient_derivative = false) const override;
  using Emns::command;
  void command(const FieldCommand& /*command*/) override {}
  std::string describe() const override;
  const std::vector<PermanentMagnet>& magnets() const { return magnets_; }

 private:
  std::vector<PermanentMagnet> magnets_;
};

}  // namespace mcrsim
