#pragma once
// The operator's inputs over time (inputs CSV: t,bx,by,bz,insertion_speed[,insertion]): linear interpolation
// between rows, the last row held. Field-and-gradient control adds either the desired gradient at the control point
// (columns gxx,gxy,gxz,gyy,gyz, T/m: dBx/dx dBx/dy dBx/dz dBy/dy dBy/dz, the calibration's packing) or the desired
// force on the distal magnet (columns fx,fy,fz, N); both need a coil-driven eMNS.
#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <vector>

#include "mcrsim/field/magnetic_field.hpp"

namespace mcrsim {

struct InputSample {
  Eigen::Vector3d field = Eigen::Vector3d::Zero();  // desired field at the control point, T
  double insertion_speed = 0.0;                     // m/s
  std::optional<double> insertion;                  // m, overrides the speed when the file has the column
  std::optional<PackedGradient> gradient;           // desired gradient at the control point, T/m (world frame)
  std::optional<Eigen::Vector3d> force;             // desired force on the distal magnet, N (world frame)
};

class InputSchedule {
 public:
  // A constant command (no inputs file).
  static InputSchedule constant(const Eigen::Vector3d& field);
  static InputSchedule load(const std::filesystem::path& path);
  // Field samples at increasing times, no insertion.
  static InputSchedule from_fields(std::vector<double> times, std::vector<Eigen::Vector3d> fields);

  InputSample at(double t) const;
  double end_time() const { return times_.back(); }
  bool has_gradient() const { return !gradients_.empty(); }
  bool has_force() const { return !forces_.empty(); }
  // The file the schedule was read from (empty for a constant or built schedule), for messages.
  const std::filesystem::path& source() const { return source_; }

 private:
  std::vector<double> times_;
  std::vector<Eigen::Vector3d> fields_;
  std::vector<double> speeds_;
  std::vector<double> insertions_;         // empty when the file has no insertion column
  std::vector<PackedGradient> gradients_;  // empty when the file has no gradient columns
  std::vector<Eigen::Vector3d> forces_;    // empty when the file has no force columns
  std::filesystem::path source_;
};

}  // namespace mcrsim
