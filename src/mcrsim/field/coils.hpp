#pragma once
// Electromagnets from their geometry, so that an eMNS can be defined without a calibration: circular current loops
// and thin finite solenoids (a current sheet), each with the exact field and gradient from complete elliptic
// integrals, optionally multiplied by a core gain (the amplification of a soft-iron core, taken as a constant).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "mcrsim/core/yaml_reader.hpp"
#include "mcrsim/field/actuation.hpp"
#include "mcrsim/field/mpem.hpp"

namespace mcrsim {

// One coil. `length` 0 is a flat loop with all turns at `center`; otherwise a solenoid of that length centred at
// `center`. The current runs right-handed about `axis`, so the field on the axis points along +axis.
struct Winding {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  // m, middle of the winding
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();   // unit
  double radius = 0.05;                              // m
  double length = 0.0;                               // m
  double turns = 1.0;
  double core_gain = 1.0;
  // Centre of the face on the +axis side (towards the workspace).
  Eigen::Vector3d front_face() const { return center + 0.5 * length * axis; }
};

// Field (T/A) and gradient (T/(m A)) of one winding carrying one ampere, at p. Exact except on the winding itself.
void winding_field(const Winding& w, const Eigen::Vector3d& p, Eigen::Vector3d& b, Eigen::Matrix3d& gradient);

// Field per ampere of a single-turn loop (radius a, at the origin, axis z) in cylindrical components
// (b_rho, b_z) at (rho, z), and of a one-turn-per-metre current sheet of half-length h; for tests and checks.
Eigen::Vector2d loop_field_cylindrical(double a, double rho, double z);
Eigen::Vector2d sheet_field_cylindrical(double a, double h, double rho, double z);

class CoilSystem final : public ActuationModel {
 public:
  CoilSystem() = default;
  CoilSystem(std::string name, std::vector<Winding> coils, Eigen::VectorXd max_current, WorkspaceBox workspace,
             Eigen::Vector3d center = Eigen::Vector3d::Zero());
  // `coils:` list of {position, axis, radius, length, turns, core_gain, max_current}, plus optional `workspace`
  // ([[xmin,xmax],[ymin,ymax],[zmin,zmax]]) and `center`; keys are read from `reader` (finish() is the caller's).
  static CoilSystem read(const YamlReader& reader);

  int coil_count() const override { return static_cast<int>(coils_.size()); }
  void coil_field(int coil, const Eigen::Vector3d& p, Eigen::Vector3d& b, Eigen::Matrix3d& gradient) const override;
  bool in_workspace(const Eigen::Vector3d& p) const override { return workspace_.contains(p); }
  Eigen::Vector3d nearest_in_workspace(const Eigen::Vector3d& p) const override { return workspace_.nearest(p); }
  std::string describe_workspace() const override { return workspace_.describe(); }
  Eigen::Vector3d workspace_center() const override { return center_; }
  std::string describe() const override;

  const std::vector<Winding>& coils() const { return coils_; }
  // Per-coil current limits (A); +inf where none is set.
  const Eigen::VectorXd& max_current() const { return max_current_; }

 private:
  std::string name_ = "coils";
  std::vector<Winding> coils_;
  Eigen::VectorXd max_current_;
  WorkspaceBox workspace_;
  Eigen::Vector3d center_ = Eigen::Vector3d::Zero();
};

// The shipped three-coil system, shaped like the paper's setup (Section III-A): three iron-cored solenoids on an
// equilateral triangular base below the workspace, tilted so that their axes meet at the workspace centre p0 (the
// frame origin) at right angles to each other; each front face is 200 mm from p0. Limit 50 A per coil; 25 mT in
// any direction at p0 needs at most about 40 A (see tests/field).
CoilSystem default_three_coil_system();

// A redundant eight-coil system for field-and-gradient control (emns: {type: coils, system: eight_coil}), laid out
// like the hemispherical OctoMag/CardioMag family: eight iron-cored solenoids below the workspace aimed at p0, four
// in an inner ring tilted 35 degrees from the vertical and four in an outer ring at 80 degrees between them, each
// front face 200 mm from p0. At p0 the 8 x 8 matrix [A; G5] has full rank, so any field and gradient can be made
// exactly, and a field alone leaves a five-dimensional choice of currents (the minimum-norm one is used).
// Limit 30 A per coil; workspace the 160 mm cube about p0.
CoilSystem eight_coil_system();

// The built-in systems by name (`system:` in a scene): default | eight_coil.
CoilSystem builtin_coil_system(const std::string& name);

}  // namespace mcrsim
