#pragma once
// The field interface the rod sees: value b(p) and gradient (grad b)(p), optionally the derivative of the
// gradient for the exact Newton matrix of magnetic forces. Every field source (uniform, MPEM calibration,
// coils from geometry, permanent magnets) implements it.
#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>

namespace mcrsim {

// The five independent components [dBx/dx dBx/dy dBx/dz dBy/dy dBy/dz] of a symmetric traceless gradient (T/m), the
// mag_manip "gradient5" packing.
using PackedGradient = Eigen::Matrix<double, 5, 1>;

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

// What the operator asks of an eMNS for one step: a field at the control point and, optionally, a gradient there or
// a force on the distal magnet (field-and-gradient control, the 8-component inverse), with the distal magnet's pose
// for systems that solve at the magnet or turn a force into a gradient.
struct FieldCommand {
  Eigen::Vector3d field = Eigen::Vector3d::Zero();  // desired field, T (world frame)
  std::optional<PackedGradient> gradient;           // desired gradient at the control point, T/m (world frame)
  std::optional<Eigen::Vector3d> force;             // desired force (grad b) m on the distal magnet, N (world)
  Eigen::Vector3d magnet_position = Eigen::Vector3d::Zero();  // world position of the most distal magnet, m
  Eigen::Vector3d magnet_moment = Eigen::Vector3d::Zero();    // its moment in the world, A m^2
};

// How the last command was met: the currents' saturation and the field error it caused at the control point.
struct CommandReport {
  bool saturated = false;
  double field_error = 0.0;        // |b_achieved - b_desired| at the control point, T
  double gradient_error = 0.0;     // |g_achieved - g_desired|, T/m (0 without a gradient command)
  bool outside_workspace = false;  // the control point lay outside the calibrated workspace
};

// An electromagnetic navigation system as the simulation loop drives it: each step the operator's desired
// field (at the workspace centre, or at the distal magnet, per the system's control mode) is turned into
// currents, and the field of those currents acts on every magnet.
class Emns : public MagneticField {
 public:
  // Applies the operator's command. Throws std::invalid_argument for a command the system cannot take at all
  // (a gradient asked of an ideal uniform field).
  virtual void command(const FieldCommand& command) = 0;
  // The field-only command b_desired (T); `distal_magnet` is the world position of the most distal magnet.
  void command(const Eigen::Vector3d& b_desired, const Eigen::Vector3d& distal_magnet) {
    FieldCommand c;
    c.field = b_desired;
    c.magnet_position = distal_magnet;
    command(c);
  }
  // How the last command was met (all zero for ideal fields).
  virtual CommandReport last_report() const { return {}; }
  // Whether gradient or force commands are possible (a current-driven system).
  virtual bool takes_gradient_commands() const { return false; }
  // Coil currents (A) after the last command; empty for ideal fields.
  virtual Eigen::VectorXd currents() const { return {}; }
  // Whether world point p lies in the volume the field model is valid for (calibrated or declared).
  virtual bool in_workspace(const Eigen::Vector3d& /*p*/) const { return true; }
  // One line naming the workspace, e.g. "x -0.123..0.101, y .. m in the eMNS frame"; empty when unbounded.
  virtual std::string describe_workspace() const { return {}; }
  // Evaluations outside the calibrated workspace so far (reported in the run summary).
  virtual long workspace_warnings() const { return 0; }
  // One line for logs and summaries, e.g. "uniform" or "mpem Navion_2 (3 coils)".
  virtual std::string describe() const = 0;
};

}  // namespace mcrsim
