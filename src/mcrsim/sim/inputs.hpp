#pragma once
// The operator's inputs over time (inputs CSV: t,bx,by,bz,insertion_speed[,insertion]): linear interpolation
// between rows, the last row held.
#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <vector>

namespace mcrsim {

struct InputSample {
  Eigen::Vector3d field = Eigen::Vector3d::Zero();  // desired field at the control point, T
  double insertion_speed = 0.0;                     // m/s
  std::optional<double> insertion;                  // m, overrides the speed when the file has the column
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

 private:
  std::vector<double> times_;
  std::vector<Eigen::Vector3d> fields_;
  std::vector<double> speeds_;
  std::vector<double> insertions_;  // empty when the file has no insertion column
};

}  // namespace mcrsim
