#pragma once
// Generated anatomies: the planar phantoms of the validation (paper Section III-C) and the vessels of the
// applications (Section IV), each with its wall mesh, its named centerlines, an entry pose and named
// targets. All in metres, made from code alone.
#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mcrsim/anatomy/centerline.hpp"
#include "mcrsim/contact/triangle_mesh.hpp"
#include "mcrsim/contact/wall_field.hpp"
#include "mcrsim/core/yaml_reader.hpp"

namespace mcrsim::anatomy {

// A region the instrument tip is steered into.
class Target {
 public:
  // The lumen of `branch` beyond arc length `s_ostium` (where it leaves its parent): points whose
  // closest centerline point lies past the ostium and that are within the local radius of it.
  static Target branch(std::string name, Centerline branch, double s_ostium);
  // A ball (an aneurysm sac). Points inside `parent`'s lumen are not part of it: the sac starts at the
  // neck.
  static Target ball(std::string name, const Eigen::Vector3d& centre, double radius,
                     std::optional<Centerline> parent = std::nullopt);

  const std::string& name() const { return name_; }
  bool contains(const Eigen::Vector3d& p) const;
  // A point well inside the region (for distance-to-target metrics).
  Eigen::Vector3d reference_point() const { return reference_; }

 private:
  enum class Kind { branch, ball };
  Target(std::string name, Kind kind) : name_(std::move(name)), kind_(kind) {}

  std::string name_;
  Kind kind_;
  Centerline centerline_;  // branch: the branch; ball: the parent vessel, if any
  bool has_centerline_ = false;
  double s_ostium_ = 0.0;
  Eigen::Vector3d centre_ = Eigen::Vector3d::Zero();
  double radius_ = 0.0;
  Eigen::Vector3d reference_ = Eigen::Vector3d::Zero();
};

struct Anatomy {
  std::string name;
  TriangleMesh mesh;                    // lumen wall, m; closed, normals into the lumen
  std::vector<Centerline> centerlines;  // first: the path from the entry; then the branches
  Pose entry;                           // inside the lumen; local +x is the insertion direction
  std::vector<Target> targets;
  // The vessels' (aortic_arch, ica_aneurysm) lumen as a signed distance on a band around the wall; none for the
  // planar phantoms, whose walls are exact polygons.
  std::shared_ptr<const WallField> field;

  const Centerline& centerline(const std::string& name) const;  // throws std::out_of_range
  const Target& target(const std::string& name) const;          // throws std::out_of_range
};

struct GeneratorOptions {
  double voxel_size = 0.0;  // m; 0: the anatomy's default (see default_voxel_size)
  // m; the vessels keep their signed distance on a band at least this wide on each side of the wall, and at
  // least default_field_band (enough for the probes of the shipped instruments at the default alarm distance).
  double field_band = 0.0;
};
double default_field_band(const std::string& name);  // m; 0 for an anatomy without a field

// Names accepted by generate(): planar_calibration, planar_vasculature, planar_freeform, aortic_arch,
// ica_aneurysm.
const std::vector<std::string>& anatomy_names();
double default_voxel_size(const std::string& name);  // throws std::invalid_argument for unknown names
Anatomy generate(const std::string& name, const GeneratorOptions& options = {});

// The generators themselves (also reached through generate()). Frames are documented in docs/anatomy.md.
Anatomy planar_calibration(const GeneratorOptions& options = {});
Anatomy planar_vasculature(const GeneratorOptions& options = {});
Anatomy planar_freeform(const GeneratorOptions& options = {});
Anatomy aortic_arch(const GeneratorOptions& options = {});
Anatomy ica_aneurysm(const GeneratorOptions& options = {});

// Dimensions of the planar phantoms (Section III-C): 200 mm x 200 mm plate, channel 4 mm high between
// z = -2 mm and z = +2 mm, centred on the origin (the eMNS workspace centre p0).
inline constexpr double kPlanarSide = 0.200;
inline constexpr double kPlanarHeight = 0.004;

}  // namespace mcrsim::anatomy
