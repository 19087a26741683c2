#pragma once
// The field sampled on a regular planar or 3-D grid, for viewers (the arrows of the paper's Fig. 1).
#include <array>
#include <vector>

#include "mcrsim/field/magnetic_field.hpp"

namespace mcrsim {

struct GridSample {
  Eigen::Vector3d position;  // m
  Eigen::Vector3d b;         // T
};

// counts[k] points from min[k] to max[k] along axis k (a count of 1 samples min[k] only, giving a plane or a line);
// x varies fastest.
std::vector<GridSample> sample_field_grid(const MagneticField& field, const Eigen::Vector3d& min,
                                          const Eigen::Vector3d& max, const std::array<int, 3>& counts);

}  // namespace mcrsim
