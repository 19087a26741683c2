// mcrsim export RUN_DIR --out DIR [--mesh M.stl --scale S] [--flip-normals]
//                                  [--field [--scene S.yaml] [--time T] [--min X,Y,Z --max X,Y,Z] [--count NX,NY,NZ]]
#include <cstdio>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli_checks.hpp"
#include "commands.hpp"
#include "mcrsim/contact/mesh_io.hpp"
#include "mcrsim/core/error.hpp"
#include "mcrsim/scene/scene.hpp"
#include "mcrsim/sim/field_export.hpp"
#include "mcrsim/sim/vtk_export.hpp"

namespace mcrsim::app {
namespace {

struct ExportOptions {
  std::string run_dir;
  std::string out;
  std::string mesh;
  double scale = 1.0;
  bool flip_normals = false;
  bool field = false;
  std::string scene;
  double time = -1.0;
  std::vector<double> grid_min, grid_max;
  std::vector<int> grid_count{9, 9, 9};
  double half_width = 0.05;
};

// The run's scene: --scene, else the scene_file its summary.json names.
std::filesystem::path run_scene_file(const ExportOptions& o) {
  if (!o.scene.empty()) return o.scene;
  const std::filesystem::path summary = std::filesystem::path(o.run_dir) / "summary.json";
  std::ifstream in(summary);
  if (!in) throw InputError(summary.string(), "", "no summary.json in the run folder; name the scene with --scene");
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  if (j.is_discarded() || !j.contains("scene_file") || !j["scene_file"].is_string()) {
    throw InputError(summary.string(), "scene_file", "the run's scene file; name the scene with --scene");
  }
  return j["scene_file"].get<std::string>();
}

int export_field(const ExportOptions& o) {
  const Scene scene = load_scene(run_scene_file(o));
  FieldGridSpec grid;
  if (!o.grid_min.empty()) grid.min = Eigen::Vector3d(o.grid_min[0], o.grid_min[1], o.grid_min[2]);
  if (!o.grid_max.empty()) grid.max = Eigen::Vector3d(o.grid_max[0], o.grid_max[1], o.grid_max[2]);
  if (grid.min.has_value() != grid.max.has_value()) {
    throw InputError("", grid.min ? "--max" : "--min", "expected both grid corners --min and --max, or neither");
  }
  if (grid.min && !(grid.min->array() <= grid.max->array()).all()) {
    throw InputError("", "--min", "expected a corner below --max on every axis");
  }
  grid.half_width = o.half_width;
  grid.counts = {o.grid_count[0], o.grid_count[1], o.grid_count[2]};
  const FieldExport r =
      export_run_field(scene, o.run_dir, o.time >= 0 ? std::optional<double>(o.time) : std::nullopt, grid, o.out);
  std::printf("field of the currents at t = %.3f s on %zu points -> %s, %s\n", r.time, r.points, r.vtp.string().c_str(),
              r.csv.string().c_str());
  return 0;
}

int run(const ExportOptions& o) {
  if (o.field) return export_field(o);
  std::optional<TriangleMesh> mesh;
  if (!o.mesh.empty()) {
    MeshPlacement placement;
    placement.scale = o.scale;
    placement.flip_normals = o.flip_normals;
    mesh = load_mesh(o.mesh, placement).mesh;
  }
  const VtkExport result = export_run_vtk(o.run_dir, o.out, mesh);
  std::printf("%zu shapes -> %s%s%s\n", result.frames, result.collection.string().c_str(),
              result.mesh ? ", mesh -> " : "", result.mesh ? result.mesh->string().c_str() : "");
  return 0;
}

Command add_export_command(CLI::App& parent) {
  auto options = std::make_shared<ExportOptions>();
  CLI::App* cmd = parent.add_subcommand(
      "export", "Write a run's shapes (and an anatomy mesh), or its eMNS field, as VTK .vtp files for ParaView");
  cmd->add_option("run_dir", options->run_dir, "Run folder (with shapes.csv; currents.csv for --field)")->required();
  cmd->add_option("--out", options->out, "Output folder")->required();
  cmd->add_option("--mesh", options->mesh, "Anatomy mesh (STL or OBJ) to export beside the shapes");
  cmd->add_option("--scale", options->scale, "Mesh unit to metres (0.001 for millimetres)")
      ->capture_default_str()
      ->check(positive(1e3));
  cmd->add_flag("--flip-normals", options->flip_normals, "Reverse the mesh's winding");
  cmd->add_flag("--field", options->field,
                "Write the eMNS's field on a grid from the run's currents (field_<t>.vtp arrows and .csv) instead");
  cmd->add_option("--scene", options->scene, "The run's scene (default: the scene_file of its summary.json)");
  cmd->add_option("--time", options->time, "Time of the run for --field, s (default: its end)")
      ->check(finite_range(0.0, 1e6));
  cmd->add_option("--min", options->grid_min, "Grid corner x,y,z for --field, m (default: centre - half width)")
      ->expected(3)
      ->delimiter(',')
      ->check(finite_range(-1e3, 1e3));
  cmd->add_option("--max", options->grid_max, "Grid corner x,y,z for --field, m")
      ->expected(3)
      ->delimiter(',')
      ->check(finite_range(-1e3, 1e3));
  cmd->add_option("--count", options->grid_count, "Grid points per axis nx,ny,nz for --field (1 = a plane)")
      ->expected(3)
      ->delimiter(',')
      ->check(CLI::Range(1, 1000));
  cmd->add_option("--half-width", options->half_width, "Half width of the default grid about the control point, m")
      ->capture_default_str()
      ->check(positive(10.0));
  return {cmd, [options] { return run(*options); }};
}

}  // namespace

MCRSIM_REGISTER_COMMAND(16, add_export_command);

}  // namespace mcrsim::app
