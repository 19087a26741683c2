#include "mcrsim/contact/contact_jacobian.hpp"

namespace mcrsim {

ContactJacobian contact_jacobian(const ContactCandidate& contact, const Eigen::Matrix3d& frame, double radius,
                                 const Eigen::Quaterniond& orientation_a, const Eigen::Quaterniond& orientation_b) {
  ContactJacobian j;
  j.node_a = contact.segment;
  j.node_b = contact.segment + 1;
  const double s = contact.parameter;
  const Eigen::Vector3d lever = -radius * contact.normal;  // axis -> surface point, world
  Eigen::Matrix3d lever_hat;
  lever_hat << 0.0, -lever.z(), lever.y(), lever.z(), 0.0, -lever.x(), -lever.y(), lever.x(), 0.0;
  // omega_world x lever = -lever_hat * omega_world, and omega_world = R * omega_body.
  const Eigen::Matrix3d rotational = -frame * lever_hat;
  j.block_a.leftCols<3>() = (1.0 - s) * frame;
  j.block_b.leftCols<3>() = s * frame;
  j.block_a.rightCols<3>() = (1.0 - s) * rotational * orientation_a.normalized().toRotationMatrix();
  j.block_b.rightCols<3>() = s * rotational * orientation_b.normalized().toRotationMatrix();
  return j;
}

}  // namespace mcrsim
