// mcrsim calibrate-emns: fit an MPEM calibration (mag_manip YAML) to measured fields.
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "mcrsim/field/calibration_fit.hpp"

namespace mcrsim::app {
namespace {

struct CalibrateOptions {
  std::string measurements;
  std::string out;
  std::string initial;
  std::string name = "Fitted";
  int sources_per_coil = 1;
  int order = 3;
  bool no_refine = false;
};

int run_calibrate(const CalibrateOptions& o) {
  const auto data = read_measurements_csv(o.measurements);
  CalibrationFitOptions options;
  options.sources_per_coil = o.sources_per_coil;
  options.exterior_order = o.order;
  options.refine_geometry = !o.no_refine;
  options.system_name = o.name;
  options.log = [](const std::string& line) { std::cout << line << "\n"; };
  std::unique_ptr<MpemCalibration> initial;
  if (!o.initial.empty()) initial = std::make_unique<MpemCalibration>(MpemCalibration::load(o.initial));
  const CalibrationFitResult fit = fit_calibration(data, options, initial.get());
  fit.calibration.save(o.out);
  std::cout << "fitted " << fit.calibration.coil_count() << " coils to " << data.size() << " measurements: rms error "
            << fit.rms_error << " T (" << 100.0 * fit.relative_rms_error << " % of rms |b|); wrote " << o.out << "\n";
  return 0;
}

Command add_calibrate_emns_command(CLI::App& parent) {
  auto options = std::make_shared<CalibrateOptions>();
  CLI::App* sub = parent.add_subcommand(
      "calibrate-emns", "Fit an MPEM calibration to measurements (CSV x,y,z,i0..i{n-1},bx,by,bz; SI units)");
  sub->add_option("measurements", options->measurements, "measurement CSV")->required();
  sub->add_option("--out", options->out, "calibration YAML to write")->required();
  sub->add_option("--initial", options->initial, "calibration YAML whose source geometry is the starting point");
  sub->add_option("--sources-per-coil", options->sources_per_coil, "sources per coil")->check(CLI::Range(1, 10));
  sub->add_option("--order", options->order, "exterior expansion order of every source")->check(CLI::Range(1, 8));
  sub->add_flag("--no-refine", options->no_refine, "keep the initial source positions and directions");
  sub->add_option("--name", options->name, "System_Name to write");
  return {sub, [options] { return run_calibrate(*options); }};
}

}  // namespace

MCRSIM_REGISTER_COMMAND(61, add_calibrate_emns_command);

}  // namespace mcrsim::app
