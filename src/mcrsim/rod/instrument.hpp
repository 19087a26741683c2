#pragma once
// The instrument as the user describes it (segments, magnets) and as the solver sees it (nodes, elements,
// lumped masses, dipoles). Segments run from proximal to distal; node 0 is the proximal end at the base.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

namespace mcrsim {

struct SegmentSpec {
  double length = 0.0;          // m
  double outer_diameter = 0.0;  // m
  double inner_diameter = 0.0;  // m (0: solid)
  double young_modulus = 0.0;   // Pa
  double poisson_ratio = 0.45;
  double density = 1100.0;  // kg/m^3
  int elements = 1;
  double magnetization = 0.0;  // A/m along the local x axis (hard-magnetic soft segment); 0: none
};

struct MagnetSpec {
  double at = 0.0;  // m, arc length of the dipole back from the distal tip
  double length = 0.0;
  double outer_diameter = 0.0;
  double inner_diameter = 0.0;
  double remanence = 0.0;                                // T
  double density = 7500.0;                               // kg/m^3 (sintered NdFeB)
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX();  // body frame, unit
  // false: the field's torque only, no gradient force (the paper's model; its future work adds the force).
  bool gradient_force = true;
};

// Moment |m| = Br V / mu0 of a tube magnet, A m^2.
double magnet_moment(const MagnetSpec& magnet);

// Cross-section and material of one element.
struct ElementProperties {
  double rest_length = 0.0;
  Eigen::Vector3d bend_twist_stiffness = Eigen::Vector3d::Zero();     // (G J, E I, E I), N m^2
  Eigen::Vector3d stretch_shear_stiffness = Eigen::Vector3d::Zero();  // (E A, k G A, k G A), N
  double mass_per_length = 0.0;                                       // kg/m
  Eigen::Vector3d inertia_per_length = Eigen::Vector3d::Zero();       // rho (J, I, I), kg m
  double outer_radius = 0.0;                                          // m
};

// A magnetic dipole rigidly attached to a node: position x + R offset, moment R moment.
struct NodeDipole {
  int node = 0;
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();  // body frame, m
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();  // body frame, A m^2
  bool gradient_force = true;                        // false: torque only (MagnetSpec::gradient_force)
};

struct Rod {
  std::vector<double> arc_length;  // of each node from the proximal end, m
  std::vector<ElementProperties> elements;
  std::vector<double> node_mass;              // lumped, kg
  std::vector<Eigen::Vector3d> node_inertia;  // lumped, body-frame principal moments, kg m^2
  std::vector<NodeDipole> dipoles;            // magnets first (in spec order), then magnetisation
  int magnet_dipoles = 0;                     // how many of `dipoles` are the spec's magnets
  double total_length() const { return arc_length.back(); }
  int nodes() const { return static_cast<int>(arc_length.size()); }
};

// Shear correction factor of a hollow circular section (Cowper 1966).
double shear_coefficient(double outer_diameter, double inner_diameter, double poisson_ratio);

// Discretises the segments into elements (each segment's `elements` equal elements), lumps mass and rotary
// inertia to the nodes, and attaches every magnet to the node nearest its dipole with a body offset.
Rod discretize(const std::vector<SegmentSpec>& segments, const std::vector<MagnetSpec>& magnets);

}  // namespace mcrsim
