// mcrsim field: actuation matrices of an eMNS at given points, or its field on a grid for viewers.
#include <iostream>
#include <memory>

#include "cli_checks.hpp"
#include "commands.hpp"
#include "mcrsim/core/error.hpp"
#include "mcrsim/field/coils.hpp"
#include "mcrsim/field/current_driven_emns.hpp"
#include "mcrsim/field/field_grid.hpp"
#include "mcrsim/field/field_io.hpp"
#include "mcrsim/field/mpem.hpp"

namespace mcrsim::app {
namespace {

struct FieldOptions {
  std::string calibration;
  std::string system;
  std::string points;
  std::string out;
  bool grid = false;
  std::vector<double> grid_min{-0.05, -0.05, 0.0};
  std::vector<double> grid_max{0.05, 0.05, 0.0};
  std::vector<int> grid_count{11, 11, 1};
  std::vector<double> currents;
  std::vector<double> field;
};

Eigen::Vector3d vec3(const std::vector<double>& v) { return {v[0], v[1], v[2]}; }

int run_field(const FieldOptions& o) {
  std::shared_ptr<const ActuationModel> model;
  if (!o.system.empty()) {
    model = std::make_shared<CoilSystem>(builtin_coil_system(o.system));
  } else if (!o.calibration.empty()) {
    model = std::make_shared<MpemCalibration>(MpemCalibration::load(o.calibration));
  } else {
    throw InputError("", "CALIBRATION", "expected a calibration file or --system default");
  }

  if (!o.grid) {
    if (o.points.empty()) throw InputError("", "--points", "expected a CSV file with columns x,y,z (or use --grid)");
    const auto points = read_points_csv(o.points);
    write_actuation_csv(*model, points, o.out);
    std::cout << "wrote " << points.size() << " points of " << model->describe() << " to " << o.out << "\n";
    return 0;
  }

  CurrentDrivenEmns emns(model, EmnsSettings{});
  if (!o.currents.empty()) {
    if (static_cast<int>(o.currents.size()) != model->coil_count()) {
      throw InputError("", "--currents", "expected " + std::to_string(model->coil_count()) + " currents (A)");
    }
    emns.set_currents(
        Eigen::Map<const Eigen::VectorXd>(o.currents.data(), static_cast<Eigen::Index>(o.currents.size())));
  } else if (!o.field.empty()) {
    emns.command(vec3(o.field), Eigen::Vector3d::Zero());
  } else {
    throw InputError("", "--grid", "expected --currents I0,I1,.. or --field BX,BY,BZ (T at the workspace centre)");
  }
  const auto grid =
      sample_field_grid(emns, vec3(o.grid_min), vec3(o.grid_max), {o.grid_count[0], o.grid_count[1], o.grid_count[2]});
  write_field_grid_csv(grid, o.out);
  std::cout << "wrote " << grid.size() << " grid points of " << model->describe() << " to " << o.out << "\n";
  return 0;
}

Command add_field_command(CLI::App& parent) {
  auto options = std::make_shared<FieldOptions>();
  CLI::App* sub = parent.add_subcommand(
      "field", "Actuation matrices A(p), G(p) of an eMNS at points (x,y,z CSV), or its field on a grid");
  sub->add_option("calibration", options->calibration, "MPEM calibration YAML (mag_manip format)");
  sub->add_option("--system", options->system, "a built-in coil system instead of a calibration")
      ->check(CLI::IsMember({"default", "eight_coil"}));
  sub->add_option("--points", options->points, "CSV with columns x,y,z (m)");
  sub->add_option("--out", options->out, "output CSV")->required();
  sub->add_flag("--grid", options->grid, "sample the field b on a grid instead (x,y,z,bx,by,bz)");
  sub->add_option("--min", options->grid_min, "grid corner x,y,z (m)")
      ->expected(3)
      ->delimiter(',')
      ->check(finite_range(-1e3, 1e3));
  sub->add_option("--max", options->grid_max, "grid corner x,y,z (m)")
      ->expected(3)
      ->delimiter(',')
      ->check(finite_range(-1e3, 1e3));
  sub->add_option("--count", options->grid_count, "grid points per axis nx,ny,nz (1 = a plane)")
      ->expected(3)
      ->delimiter(',')
      ->check(CLI::Range(1, 100000));
  sub->add_option("--currents", options->currents, "coil currents (A) for --grid")
      ->delimiter(',')
      ->check(finite_range(-1e6, 1e6));
  sub->add_option("--field", options->field, "desired field (T) at the workspace centre for --grid")
      ->expected(3)
      ->delimiter(',')
      ->check(finite_range(-10.0, 10.0));
  return {sub, [options] { return run_field(*options); }};
}

}  // namespace

MCRSIM_REGISTER_COMMAND(60, add_field_command);

}  // namespace mcrsim::app
