#pragma once
// The eMNS's field of a recorded run on a grid, from the currents the run wrote (currents.csv) at a chosen time:
// arrows for ParaView (a .vtp point set with the field vector "B" and its magnitude) and the same numbers as CSV.
#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <optional>

#include "mcrsim/scene/scene.hpp"

namespace mcrsim {

struct FieldGridSpec {
  // m, world; absent: the eMNS's control point +- `half_width` (on an axis with one point, the control point's plane)
  std::optional<Eigen::Vector3d> min, max;
  double half_width = 0.05;  // m
  std::array<int, 3> counts{9, 9, 9};
};

struct FieldExport {
  double time = 0.0;         // s, of the currents.csv row used (the last at or before the asked time)
  Eigen::VectorXd currents;  // A
  std::size_t points = 0;
  std::filesystem::path vtp, csv;
};

// Reads run_dir/currents.csv, builds the scene's eMNS with those currents and writes out/field_<t>.vtp and
// out/field_<t>.csv. `time` absent: the last row. Errors (no currents.csv, a coil count that is not the scene's,
// a time before the run) are InputErrors naming the file.
FieldExport export_run_field(const Scene& scene, const std::filesystem::path& run_dir, std::optional<double> time,
                             const FieldGridSpec& grid, const std::filesystem::path& out);

}  // namespace mcrsim
