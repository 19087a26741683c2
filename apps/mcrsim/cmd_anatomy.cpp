// `mcrsim anatomy NAME --out DIR`: writes a generated anatomy's wall mesh (STL, OBJ) and centerlines.
#include <fmt/format.h>

#include <filesystem>
#include <iostream>
#include <string>

#include "cli_checks.hpp"
#include "commands.hpp"
#include "mcrsim/anatomy/anatomy.hpp"
#include "mcrsim/anatomy/mesh_export.hpp"
#include "mcrsim/core/error.hpp"

namespace mcrsim::app {
namespace {

struct AnatomyArgs {
  std::string name;
  std::string out = ".";
  double resolution = 0.0;
};

int run_anatomy(const AnatomyArgs& args) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(args.out, ec);
  if (ec) throw InputError(args.out, "--out", "a directory that can be created (" + ec.message() + ")");
  anatomy::GeneratorOptions options;
  options.voxel_size = args.resolution;
  const anatomy::Anatomy a = anatomy::generate(args.name, options);
  const fs::path dir(args.out);
  anatomy::export_mesh(a.mesh, dir / (a.name + ".stl"), anatomy::MeshFormat::stl);
  anatomy::export_mesh(a.mesh, dir / (a.name + ".obj"), anatomy::MeshFormat::obj);
  anatomy::write_centerline_csv(a.centerlines, dir / (a.name + "_centerline.csv"));
  const auto& p = a.entry.position;
  const auto& q = a.entry.orientation;
  std::cout << fmt::format(
      "{}: {} vertices, {} triangles; entry [{:.6g}, {:.6g}, {:.6g}] q [{:.6g}, {:.6g}, {:.6g}, {:.6g}]\n", a.name,
      a.mesh.vertices.size(), a.mesh.triangles.size(), p.x(), p.y(), p.z(), q.x(), q.y(), q.z(), q.w());
  for (const auto& t : a.targets) {
    const auto r = t.reference_point();
    std::cout << fmt::format("  target {}: near [{:.6g}, {:.6g}, {:.6g}]\n", t.name(), r.x(), r.y(), r.z());
  }
  std::cout << fmt::format("wrote {}\n", (dir / a.name).string() + "{.stl,.obj,_centerline.csv}");
  return 0;
}

Command add_anatomy_command(CLI::App& parent) {
  auto args = std::make_shared<AnatomyArgs>();
  CLI::App* sub =
      parent.add_subcommand("anatomy", "Generate an anatomy: wall mesh (STL, OBJ) and centerline CSV, in metres");
  sub->add_option("name", args->name,
                  "planar_calibration, planar_vasculature, planar_freeform, aortic_arch or ica_aneurysm")
      ->required()
      ->check(CLI::IsMember(anatomy::anatomy_names()));
  sub->add_option("--out", args->out, "output directory (created if missing)");
  sub->add_option("--resolution", args->resolution, "voxel size of the polygonisation, m (default: per anatomy)")
      ->check(finite_range(1e-5, 0.01));
  return {sub, [args] { return run_anatomy(*args); }};
}

}  // namespace

MCRSIM_REGISTER_COMMAND(40, add_anatomy_command);

}  // namespace mcrsim::app
