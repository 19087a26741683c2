// mcrsim export RUN_DIR --out DIR [--mesh M.stl --scale S] [--flip-normals]
#include <cstdio>
#include <memory>

#include "cli_checks.hpp"
#include "commands.hpp"
#include "mcrsim/contact/mesh_io.hpp"
#include "mcrsim/sim/vtk_export.hpp"

namespace mcrsim::app {
namespace {

struct ExportOptions {
  std::string run_dir;
  std::string out;
  std::string mesh;
  double scale = 1.0;
  bool flip_normals = false;
};

int run(const ExportOptions& o) {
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
  CLI::App* cmd =
      parent.add_subcommand("export", "Write a run's shapes (and an anatomy mesh) as VTK .vtp files for ParaView");
  cmd->add_option("run_dir", options->run_dir, "Run folder (with shapes.csv)")->required();
  cmd->add_option("--out", options->out, "Output folder")->required();
  cmd->add_option("--mesh", options->mesh, "Anatomy mesh (STL or OBJ) to export beside the shapes");
  cmd->add_option("--scale", options->scale, "Mesh unit to metres (0.001 for millimetres)")
      ->capture_default_str()
      ->check(positive(1e3));
  cmd->add_flag("--flip-normals", options->flip_normals, "Reverse the mesh's winding");
  return {cmd, [options] { return run(*options); }};
}

}  // namespace

MCRSIM_REGISTER_COMMAND(16, add_export_command);

}  // namespace mcrsim::app
