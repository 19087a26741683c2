#pragma once
// The loads that act on single nodes (gravity, the magnets), behind one small interface: each gives its energy, its
// generalised force on the nodes (world force, body torque) and that force's Jacobian. The stepper lists them once
// (rod/backward_euler.cpp, node_loads()) and static_forces, the Newton assembly and energy all go through that list,
// so that a new load is one type and one line there. The elastic elements and inertia are the stepper's own.
#include <Eigen/Core>
#include <vector>

#include "mcrsim/core/value_types.hpp"
#include "mcrsim/field/magnetic_field.hpp"
#include "mcrsim/rod/block_tridiagonal.hpp"
#include "mcrsim/rod/forces/magnetic_dipole.hpp"
#include "mcrsim/rod/instrument.hpp"
#include "mcrsim/rod/rod_state.hpp"

namespace mcrsim {

// What a load sees of the rod at one state.
struct LoadContext {
  const Rod& rod;
  const RodState& state;           // node positions and orientations
  const MagneticField* field;      // null: the matrix of a kept iterate, from the Jacobians kept with it
  const Eigen::Vector3d& gravity;  // m/s^2
  int first = 0;                   // nodes before it carry no unknowns and are skipped
  // With a null field: the magnets' wrench Jacobians kept with the iterate (one per rod dipole).
  const std::vector<Matrix6d>* kept_dipole_jacobians = nullptr;
};

class NodeLoad {
 public:
  virtual ~NodeLoad() = default;
  // Potential energy, J.
  virtual double energy(const LoadContext& c) const = 0;
  // residual[i] -= force on node i; with a matrix, its diagonal blocks get -d force / d (x, delta) (the load's
  // stiffness). Nodes from c.first on.
  virtual void add(const LoadContext& c, std::vector<Vector6d>& residual, BlockTridiagonal* matrix) const = 0;
};

// The weight of the lumped node masses, m g.
class GravityLoad final : public NodeLoad {
 public:
  double energy(const LoadContext& c) const override {
    double e = 0.0;
    for (std::size_t i = 0; i < c.state.position.size(); ++i)
      e -= c.rod.node_mass[i] * c.gravity.dot(c.state.position[i]);
    return e;
  }
  void add(const LoadContext& c, std::vector<Vector6d>& residual, BlockTridiagonal* /*constant force*/) const override {
    for (auto i = static_cast<std::size_t>(c.first); i < residual.size(); ++i)
      residual[i].head<3>() -= c.rod.node_mass[i] * c.gravity;
  }
};

// The field's wrench on every dipole of the rod (rod/forces/magnetic_dipole.hpp).
class DipoleLoad final : public NodeLoad {
 public:
  double energy(const LoadContext& c) const override {
    double e = 0.0;
    for (const NodeDipole& d : c.rod.dipoles) {
      const auto i = static_cast<std::size_t>(d.node);
      e += dipole_wrench(d, c.state.position[i], c.state.orientation[i], *c.field, false).energy;
    }
    return e;
  }
  void add(const LoadContext& c, std::vector<Vector6d>& residual, BlockTridiagonal* matrix) const override {
    for (std::size_t k = 0; k < c.rod.dipoles.size(); ++k) {
      const NodeDipole& d = c.rod.dipoles[k];
      if (d.node < c.first) continue;
      const auto i = static_cast<std::size_t>(d.node);
      if (!c.field) {  // the matrix of a kept iterate, from the Jacobians kept with it
        if (matrix) matrix->diag(d.node) -= (*c.kept_dipole_jacobians)[k];
        continue;
      }
      const DipoleWrench w = dipole_wrench(d, c.state.position[i], c.state.orientation[i], *c.field, matrix != nullptr);
      residual[i] -= w.wrench;
      if (matrix) matrix->diag(d.node) -= w.jacobian;
    }
  }
};

}  // namespace mcrsim
