#pragma once
// The field interface the rod sees: value b(p) and gradient (grad b)(p), optionally the derivative of the
// gradient for the exact Newton matrix of magnetic forces. Every field source (uniform, MPEM calibration,
// coils from geometry, permanent magnets) implements it.
#include <Eigen/Core>
#include <array>
#include <string>

namespace mcrsim {

struct FieldSample {
  Eigen::Vector3d b = Eigen::Vector3d::Zero();         // T
  Eigen::Matrix3d gradient = Eigen::Matrix3d::Zero();  // G(i, j) = d b_i / d p_j, T/m (symmetric, traceless)
  // d G / d p_k, T/m^2; filled only when asked for (sample(p, true)).
  std::array<Eigen::Matrix3d, 3> gradient_derivative{Eigen::Matrix3d::Zero(), Eigen::Matrix3d::Zero(),
                                                     Eigen::Matrix3d::Zero()};
};

class MagneticField {
 public:
  virtual ~MagneticField() = default;
  // Field at world point p (m). With `with_gradient_derivative`, also dG/dp.
  virtual FieldSample sample(const Eigen::Vector3d& p, bool with_gradient_derivative = false) const = 0;

 protected:
  // dG/dp by central differences of the model's analytic gradient, for models without a closed form.
  std::array<Eigen::Matrix3d, 3> gradient_derivative_by_differences(const Eigen::Vector3d& p, double step) const;
};

// An electromagnetic navigation system as the simulation loop drives it: each step the operator's desired
// field (at the workspace centre, or at the distal magnet, per the system's control mode) is turned into
// currents, and the field of those currents acts on every magnet.
class Emns : public MagneticField {
 public:
  // Applies the operator's command b_desired (T). `distal_magnet` is the world position of the most distal
  // magnet, for systems that solve the currents at the magnet.
  virtual void command(const Eigen::Vector3d& b_desired, const Eigen::Vector3d& distal_magnet) = 0;
  // Coil currents (A) after the last command; empty for ideal fields.
  virtual Eigen::VectorXd currents() const { return {}; }
  // Evaluations outside the calibrated workspace so far (reported in the run summary).
  virtual long workspace_warnings() const { return 0; }
  // One line for logs and summaries, e.g. "uniform" or "mpem Navion_2 (3 coils)".
  virtual std::string describe() const = 0;
};

}  // namespace mcrsim
