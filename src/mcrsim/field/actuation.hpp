#pragma once
// A current-driven eMNS is linear in its coil currents (eq. 1-2): b(p) = A(p) i + b_background(p) and likewise for the
// gradient. Every such model (MPEM calibration, coils from geometry) exposes the per-ampere field and gradient of each
// coil; the actuation matrices, the field of given currents and the backward model are built on that alone.
#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "mcrsim/field/magnetic_field.hpp"

namespace mcrsim {

using FieldActuation = Eigen::Matrix<double, 3, Eigen::Dynamic>;  // A(p): T/A, column j = coil j
using GradientActuation =
    Eigen::Matrix<double, 5, Eigen::Dynamic>;  // [dBx/dx dBx/dy dBx/dz dBy/dy dBy/dz] x n, T/(m A)

class ActuationModel {
 public:
  virtual ~ActuationModel() = default;
  virtual int coil_count() const = 0;
  // Field (T/A) and gradient G(i,j) = d b_i / d p_j (T/(m A)) of `coil` carrying one ampere, at p in the model frame.
  virtual void coil_field(int coil, const Eigen::Vector3d& p, Eigen::Vector3d& b, Eigen::Matrix3d& gradient) const = 0;
  // d G / d p_k (T/(m^2 A)) of `coil`, when the model has it in closed form; false means "use differences".
  virtual bool coil_gradient_derivative(int coil, const Eigen::Vector3d& p,
                                        std::array<Eigen::Matrix3d, 3>& gradient_derivative) const;
  // Current-independent background field and gradient (MPEM `Offset`); zero unless a model has one.
  virtual void background_field(const Eigen::Vector3d& p, Eigen::Vector3d& b, Eigen::Matrix3d& gradient) const;
  // Whether p lies in the volume the model is valid (calibrated) for.
  virtual bool in_workspace(const Eigen::Vector3d& p) const;
  // The point of that volume nearest to p (p itself inside it, or for an unbounded model).
  virtual Eigen::Vector3d nearest_in_workspace(const Eigen::Vector3d& p) const { return p; }
  // The volume in words, e.g. "x -0.1..0.1 m, y -0.1..0.1 m, z -0.1..0.1 m"; empty when unbounded.
  virtual std::string describe_workspace() const { return {}; }
  // The point the operator's field is commanded at by default (the paper's p0), model frame.
  virtual Eigen::Vector3d workspace_center() const;
  virtual std::string describe() const = 0;
};

// [G00 G01 G02 G11 G12] of a symmetric traceless gradient (the mag_manip "gradient5" packing), and back.
PackedGradient pack_gradient(const Eigen::Matrix3d& gradient);
Eigen::Matrix3d unpack_gradient(const PackedGradient& g);

// A(p) into `field` (resized only when its column count differs, so a reused matrix never allocates).
void field_actuation(const ActuationModel& model, const Eigen::Vector3d& p, FieldActuation& field);
// A(p) and the packed gradient actuation in one pass.
void actuation(const ActuationModel& model, const Eigen::Vector3d& p, FieldActuation& field,
               GradientActuation& gradient);
// The full 3x3 gradient per ampere of every coil (`gradients` resized to n only when needed).
void gradient_per_coil(const ActuationModel& model, const Eigen::Vector3d& p, std::vector<Eigen::Matrix3d>& gradients);
// Field and gradient of the given currents (A), background included; allocation-free.
FieldSample field_for_currents(const ActuationModel& model, const Eigen::Vector3d& p, const Eigen::VectorXd& currents);

}  // namespace mcrsim
