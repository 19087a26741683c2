#include "mcrsim/rod/rod_state.hpp"

namespace mcrsim {

RodState straight_state(const Rod& rod, const Pose& base) {
  RodState s;
  const Eigen::Vector3d axis = base.orientation * Eigen::Vector3d::UnitX();
  for (double arc : rod.arc_length) {
    s.position.emplace_back(base.position + arc * axis);
    s.orientation.push_back(base.orientation);
    s.velocity.emplace_back(Eigen::Vector3d::Zero());
    s.angular_velocity.emplace_back(Eigen::Vector3d::Zero());
  }
  return s;
}

}  // namespace mcrsim
