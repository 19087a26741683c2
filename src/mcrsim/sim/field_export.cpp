#include "mcrsim/sim/field_export.hpp"

#include <fmt/format.h>

#include "mcrsim/core/error.hpp"
#include "mcrsim/core/numeric_csv.hpp"
#include "mcrsim/field/current_driven_emns.hpp"
#include "mcrsim/field/field_grid.hpp"
#include "mcrsim/field/field_io.hpp"
#include "mcrsim/sim/vtk_export.hpp"

namespace mcrsim {

FieldExport export_run_field(const Scene& scene, const std::filesystem::path& run_dir, std::optional<double> time,
                             const FieldGridSpec& spec, const std::filesystem::path& out) {
  if (scene.emns.type != EmnsSpec::Type::current_driven) {
    throw InputError(scene.file.string(), "emns.type", "a coil-driven eMNS (mpem or coils) to export the field of");
  }
  const std::filesystem::path file = run_dir / "currents.csv";
  if (!std::filesystem::exists(file)) {
    throw InputError(file.string(), "", "no currents.csv in the run folder (was the run's eMNS driven by coils?)");
  }
  const NumericCsv csv = read_numeric_csv(file);
  const Eigen::Index t = csv.require("t", "time in seconds");
  const int coils = scene.emns.model->coil_count();
  std::vector<Eigen::Index> columns;
  for (int j = 0; j < coils; ++j) columns.push_back(csv.require(fmt::format("i{}", j), "coil current in A"));
  if (csv.has(fmt::format("i{}", coils))) {
    throw InputError(
        file.string(), "columns i0..",
        "expected the " + std::to_string(coils) + " coils of " + scene.file.string() + ", the file has more");
  }
  if (csv.values.rows() == 0) throw InputError(file.string(), "", "expected at least one row of currents");
  Eigen::Index row = csv.values.rows() - 1;
  if (time) {
    if (*time < csv.values(0, t)) {
      throw InputError(file.string(), "--time", fmt::format("expected a time of the run, from {} s", csv.values(0, t)));
    }
    while (row > 0 && csv.values(row, t) > *time + 1e-12) --row;
  }
  FieldExport result;
  result.time = csv.values(row, t);
  result.currents.resize(coils);
  for (int j = 0; j < coils; ++j) result.currents[j] = csv.values(row, columns[static_cast<std::size_t>(j)]);

  CurrentDrivenEmns emns(scene.emns.model, scene.emns.settings);
  emns.set_currents(result.currents);
  const Eigen::Vector3d center = scene.emns.settings.center;
  Eigen::Vector3d min = spec.min.value_or(center - Eigen::Vector3d::Constant(spec.half_width));
  Eigen::Vector3d max = spec.max.value_or(center + Eigen::Vector3d::Constant(spec.half_width));
  // A default grid one point thick on an axis is the plane (or line) through the control point.
  for (int k = 0; k < 3; ++k) {
    if (!spec.min && spec.counts[static_cast<std::size_t>(k)] == 1) min[k] = max[k] = center[k];
  }
  const std::vector<GridSample> grid = sample_field_grid(emns, min, max, spec.counts);
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec) throw InputError(out.string(), "", "cannot create the output folder: " + ec.message());
  const std::string stem = fmt::format("field_{:.3f}", result.time);
  result.vtp = out / (stem + ".vtp");
  result.csv = out / (stem + ".csv");
  std::vector<Eigen::Vector3d> points, field;
  for (const GridSample& g : grid) {
    points.push_back(g.position);
    field.push_back(g.b);
  }
  write_point_vectors_vtp(result.vtp, points, field, "B");
  write_field_grid_csv(grid, result.csv.string());
  result.points = grid.size();
  return result;
}

}  // namespace mcrsim
