#include "mcrsim/field/permanent_magnets.hpp"

#include <numbers>

#include "mcrsim/field/dipole.hpp"

namespace mcrsim {

std::vector<PermanentMagnet> PermanentMagnetSystem::read(const YamlReader& reader) {
  std::vector<PermanentMagnet> magnets;
  for (const YamlReader& m : reader.sequence_of_maps("magnets")) {
    const Pose pose = m.pose("pose");
    double moment = 0.0;
    if (m.has("moment")) {
      moment = m.number("moment", Range{-1e6, 1e6, "a dipole moment in A m^2 along the magnet's local z"});
      if (m.has("remanence") || m.has("volume"))
        m.fail("moment", "expected either moment or remanence and volume, not both");
    } else {
      const double remanence = m.number("remanence", Range{-3.0, 3.0, "a remanence in T, -3 .. 3"});
      const double volume = m.number("volume", Range{1e-15, 10.0, "a magnet volume in m^3 > 0"});
      moment = remanence * volume / kVacuumPermeability;
    }
    m.finish();
    magnets.push_back({pose.position, moment * (pose.orientation * Eigen::Vector3d::UnitZ())});
  }
  return magnets;
}

FieldSample PermanentMagnetSystem::sample(const Eigen::Vector3d& p, bool with_gradient_derivative) const {
  FieldSample s;
  Eigen::Vector3d b;
  Eigen::Matrix3d g;
  std::array<Eigen::Matrix3d, 3> d;
  const double k = kVacuumPermeability / (4.0 * std::numbers::pi);
  for (const auto& m : magnets_) {
    dipole_field(k * m.moment, p - m.position, b, g, with_gradient_derivative ? &d : nullptr);
    s.b += b;
    s.gradient += g;
    if (with_gradient_derivative) {
      for (std::size_t i = 0; i < 3; ++i) s.gradient_derivative[i] += d[i];
    }
  }
  return s;
}

std::string PermanentMagnetSystem::describe() const {
  return "permanent (" + std::to_string(magnets_.size()) + " fixed dipole magnets)";
}

}  // namespace mcrsim
