#pragma once
// CSV files of the field commands: evaluation points in, actuation matrices or a sampled field out.
#include <Eigen/Core>
#include <string>
#include <vector>

#include "mcrsim/field/actuation.hpp"
#include "mcrsim/field/field_grid.hpp"

namespace mcrsim {

// Columns x, y, z (m) of a CSV file (other columns are ignored); errors name file, line and column.
std::vector<Eigen::Vector3d> read_points_csv(const std::string& path);

// x,y,z,A{i}{j}..,G{k}{j}..: A(p) row-major (i = field component, j = coil) and the packed gradient actuation
// (k = dBx/dx, dBx/dy, dBx/dz, dBy/dy, dBy/dz), the layout of ../shared/data/navion/mpem_golden_public.csv.
// Numbers with 17 significant digits.
void write_actuation_csv(const ActuationModel& model, const std::vector<Eigen::Vector3d>& points,
                         const std::string& path);

// x,y,z,bx,by,bz per grid point.
void write_field_grid_csv(const std::vector<GridSample>& grid, const std::string& path);

}  // namespace mcrsim
