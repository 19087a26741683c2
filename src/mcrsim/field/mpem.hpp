#pragma once
// Multipole electromagnet model (MPEM, the paper's ref. [28]) of a calibrated eMNS, in the calibration's own frame.
// Each coil is a sum of sources; a source is an axisymmetric scalar-potential expansion about its position s and unit
// direction z, with interior coefficients a_n (A_Coeff) and exterior coefficients b_n (B_Coeff):
//   phi(p) = sum_n a_n rho^n P_n(u) + sum_n b_n rho^-(n+1) P_n(u),  r = p - s, rho = |r|, u = r.z / rho,
// per ampere, with plain Legendre polynomials P_n, and b = -grad phi. Data layout and file format: mag_manip
// calibration YAML (see ../shared/data/navion/README.md).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "mcrsim/core/yaml_reader.hpp"
#include "mcrsim/field/actuation.hpp"

namespace mcrsim {

struct MpemSource {
  std::string name;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();    // m
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();  // unit
  std::vector<double> interior;                          // a_1, a_2, ... (A_Coeff), T m^(1-n)/A
  std::vector<double> exterior;                          // b_1, b_2, ... (B_Coeff), T m^(n+2)/A
};

struct MpemCoil {
  std::string name;
  std::vector<MpemSource> sources;
};

struct WorkspaceBox {
  Eigen::Vector3d min = Eigen::Vector3d::Constant(-1e300);
  Eigen::Vector3d max = Eigen::Vector3d::Constant(1e300);
  bool contains(const Eigen::Vector3d& p) const;
  Eigen::Vector3d center() const;
  bool bounded() const { return (max.array() < 1e299).all() && (min.array() > -1e299).all(); }
  Eigen::Vector3d nearest(const Eigen::Vector3d& p) const { return p.cwiseMax(min).cwiseMin(max); }
  // "x -0.123..0.101 m, y -0.09..0.134 m, z -0.1216..0.1216 m"; empty when unbounded.
  std::string describe() const;
};

// Reads a `[[xmin, xmax], [ymin, ymax], [zmin, zmax]]` box (m) from `key` (required).
WorkspaceBox read_workspace_box(const YamlReader& reader, const std::string& key);

// Scalar potential per ampere of one source at p.
double mpem_potential(const MpemSource& source, const Eigen::Vector3d& p);
// Field b = -grad phi (T/A) and gradient -grad grad phi (T/(m A)) of one source at p; no allocation. Exactly at the
// source position the exterior terms are singular; the point is then moved by 1e-12 m along the source axis.
void mpem_field(const MpemSource& source, const Eigen::Vector3d& p, Eigen::Vector3d& b, Eigen::Matrix3d& gradient);

class MpemCalibration final : public ActuationModel {
 public:
  MpemCalibration() = default;
  // Reads a mag_manip calibration file; every error names the file and the key.
  static MpemCalibration load(const std::string& path);
  static MpemCalibration read(const YamlReader& root);
  // The same format, numbers with 17 significant digits (exact round trip).
  std::string to_yaml() const;
  void save(const std::string& path) const;

  int coil_count() const override { return static_cast<int>(coils.size()); }
  void coil_field(int coil, const Eigen::Vector3d& p, Eigen::Vector3d& b, Eigen::Matrix3d& gradient) const override;
  // Closed form for coils made only of dipoles (b_1) and uniform terms (a_1), as in the Navion calibration, when
  // there is no Offset background.
  bool coil_gradient_derivative(int coil, const Eigen::Vector3d& p,
                                std::array<Eigen::Matrix3d, 3>& gradient_derivative) const override;
  void background_field(const Eigen::Vector3d& p, Eigen::Vector3d& b, Eigen::Matrix3d& gradient) const override;
  bool in_workspace(const Eigen::Vector3d& p) const override { return workspace.contains(p); }
  Eigen::Vector3d nearest_in_workspace(const Eigen::Vector3d& p) const override { return workspace.nearest(p); }
  std::string describe_workspace() const override { return workspace.describe(); }
  Eigen::Vector3d workspace_center() const override { return Eigen::Vector3d::Zero(); }
  std::string describe() const override;

  std::string system_name;
  std::vector<MpemCoil> coils;    // in Coil_List order: the column order of A(p)
  std::vector<MpemCoil> offsets;  // tags containing "Offset": current-independent background
  WorkspaceBox workspace;
};

}  // namespace mcrsim
