#include "mcrsim/sim/recorder.hpp"

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "mcrsim/core/error.hpp"

namespace mcrsim {

namespace {
std::ofstream open(const std::filesystem::path& path) {
  std::ofstream out(path);
  if (!out) throw InputError(path.string(), "", "cannot write the file (is the output folder writable?)");
  return out;
}
}  // namespace

RunRecorder::RunRecorder(const std::filesystem::path& directory, int shape_every)
    : directory_(directory), shape_every_(shape_every) {
  std::error_code ec;
  std::filesystem::create_directories(directory, ec);
  if (ec) throw InputError(directory.string(), "", "cannot create the output folder: " + ec.message());
  tip_ = open(directory / "tip.csv");
  shapes_ = open(directory / "shapes.csv");
  field_ = open(directory / "inputs_applied.csv");
  tip_ << "t,x,y,z,qx,qy,qz,qw\n";
  shapes_ << "step,t,node,x,y,z,qx,qy,qz,qw\n";
  advancer_ = open(directory / "advancer.csv");
  advancer_ << "t,inserted_length,insertion_speed,advancer_force,stalled\n";
  contacts_ = open(directory / "contacts.csv");
  // Normals and forces to round-trip precision, so that Coulomb's law can be checked on the records themselves
  // (|f - (f.n) n| <= mu f.n to round-off); gap: the contact's gap at the end of the step (0 when closed).
  contacts_ << "t,segment,parameter,x,y,z,nx,ny,nz,fx,fy,fz,normal_force,gap\n";
}

void RunRecorder::write_shape(const Simulation& sim) {
  const RodState& s = sim.state();
  for (int i = 0; i < s.nodes(); ++i) {
    const auto u = static_cast<std::size_t>(i);
    const Eigen::Vector3d& p = s.position[u];
    const Eigen::Quaterniond& q = s.orientation[u];
    shapes_ << fmt::format("{},{:.6f},{},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g},{:.9g}\n", sim.totals().steps,
                           sim.time(), i, p.x(), p.y(), p.z(), q.x(), q.y(), q.z(), q.w());
  }
}

void RunRecorder::start(const Simulation& sim) {
  started_ = true;
  const InputSample& c = sim.command();
  gradient_columns_ = c.gradient.has_value();
  force_columns_ = c.force.has_value();
  field_ << "t,bx,by,bz,insertion_speed" << (gradient_columns_ ? ",gxx,gxy,gxz,gyy,gyz" : "")
         << (force_columns_ ? ",fx,fy,fz" : "") << "\n";
  const Eigen::Index coils = sim.emns().currents().size();
  if (coils == 0) return;
  // The currents of each step's command (A, in the eMNS's coil order) and whether a limit cost that command's
  // field: the field at the control point follows from them with the eMNS model.
  currents_ = open(directory_ / "currents.csv");
  currents_ << "t";
  for (Eigen::Index j = 0; j < coils; ++j) currents_ << ",i" << j;
  currents_ << ",saturated\n";
}

void RunRecorder::record(const Simulation& sim) {
  if (!started_) start(sim);
  const RodState& s = sim.state();
  const Eigen::Vector3d& p = s.position.back();
  const Eigen::Quaterniond& q = s.orientation.back();
  tip_ << fmt::format("{:.6f},{:.12g},{:.12g},{:.12g},{:.12g},{:.12g},{:.12g},{:.12g}\n", sim.time(), p.x(), p.y(),
                      p.z(), q.x(), q.y(), q.z(), q.w());
  const InputSample& c = sim.command();
  // Shortest round-trip numbers: read back as an inputs file, every row time is the step's own time and every
  // value the command it applied, so the interpolation reproduces each command exactly (a bit-identical replay).
  field_ << fmt::format("{},{},{},{},{}", sim.time(), c.field.x(), c.field.y(), c.field.z(), c.insertion_speed);
  if (gradient_columns_) {
    const PackedGradient g = c.gradient.value_or(PackedGradient::Zero());
    field_ << fmt::format(",{},{},{},{},{}", g[0], g[1], g[2], g[3], g[4]);
  }
  if (force_columns_) {
    const Eigen::Vector3d f = c.force.value_or(Eigen::Vector3d::Zero());
    field_ << fmt::format(",{},{},{}", f.x(), f.y(), f.z());
  }
  field_ << "\n";
  if (currents_.is_open()) {
    // Shortest round-trip numbers, so that the field recomputed from them is the one the simulation used.
    currents_ << fmt::format("{}", sim.time());
    const Eigen::VectorXd i = sim.emns().currents();
    for (Eigen::Index j = 0; j < i.size(); ++j) currents_ << fmt::format(",{}", i[j]);
    currents_ << (sim.emns().last_report().saturated ? ",1\n" : ",0\n");
  }
  advancer_ << fmt::format("{:.6f},{:.9g},{:.9g},{:.9g},{}\n", sim.time(), sim.inserted_length(), c.insertion_speed,
                           sim.advancer_force(), sim.advancer_stalled() ? 1 : 0);
  for (const RodContact& k : sim.contacts()) {
    contacts_ << fmt::format(
        "{:.6f},{},{:.6f},{:.9g},{:.9g},{:.9g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.6g}\n",
        sim.time(), k.segment, k.parameter, k.point.x(), k.point.y(), k.point.z(), k.normal.x(), k.normal.y(),
        k.normal.z(), k.force.x(), k.force.y(), k.force.z(), k.normal_force, k.end_gap);
  }
  if (sim.totals().steps % shape_every_ == 0) write_shape(sim);
}

void RunRecorder::finish(const Simulation& sim, double wall_time, const std::string& error) {
  if (sim.totals().steps % shape_every_ != 0) write_shape(sim);  // the final shape is always recorded
  tip_.flush();
  shapes_.flush();
  field_.flush();
  advancer_.flush();
  contacts_.flush();
  if (currents_.is_open()) currents_.flush();
  const RodState& s = sim.state();
  const Eigen::Vector3d tip = s.position.back();
  const Eigen::Vector3d direction = s.orientation.back() * Eigen::Vector3d::UnitX();
  const RodEnergy energy = sim.energy();
  const auto steps = sim.totals().steps;
  nlohmann::ordered_json j;
  j["scene"] = sim.scene().name;
  if (!sim.scene().file.empty())
    j["scene_file"] = std::filesystem::absolute(sim.scene().file).lexically_normal().string();
  j["status"] = error.empty() ? "finished" : "failed";
  if (!error.empty()) j["error"] = error;
  j["steps"] = steps;
  j["simulated_time"] = sim.time();
  j["time_step"] = sim.time_step();
  j["wall_time"] = wall_time;
  j["steps_per_second"] = wall_time > 0.0 ? static_cast<double>(steps) / wall_time : 0.0;
  j["real_time_factor"] = wall_time > 0.0 ? sim.time() / wall_time : 0.0;
  j["final_tip"] = {{"position", {tip.x(), tip.y(), tip.z()}},
                    {"direction", {direction.x(), direction.y(), direction.z()}}};
  j["max_contact_force"] = sim.totals().max_contact_force;
  j["contacts_per_step"] = steps > 0 ? static_cast<double>(sim.totals().contacts) / static_cast<double>(steps) : 0.0;
  j["mean_contact_force"] = steps > 0 ? sim.totals().contact_force_sum / static_cast<double>(steps) : 0.0;
  j["max_total_contact_force"] = sim.totals().max_total_contact_force;
  j["inserted_length"] = sim.inserted_length();
  j["max_advancer_force"] = sim.totals().max_advancer_force;
  if (const auto& limit = sim.scene().instrument.max_advancer_force) {
    j["advancer"] = {{"max_force", *limit},
                     {"stalled_steps", sim.totals().advancer_stalls},
                     {"first_stall_time", sim.totals().first_stall >= 0.0 ? nlohmann::json(sim.totals().first_stall)
                                                                          : nlohmann::json(nullptr)}};
  }
  j["tip_path_length"] = sim.totals().tip_path_length;
  if (sim.has_target()) {
    j["task"] = {{"anatomy", sim.scene().anatomy},
                 {"target", sim.scene().target},
                 {"target_reached", sim.tip_in_target()},
                 {"first_reached_time",
                  sim.first_reached() >= 0.0 ? nlohmann::json(sim.first_reached()) : nlohmann::json(nullptr)}};
  }
  j["nodes"] = sim.rod().nodes();
  j["newton_iterations_per_step"] =
      steps > 0 ? static_cast<double>(sim.totals().newton_iterations) / static_cast<double>(steps) : 0.0;
  j["retried_substeps"] = sim.totals().substeps;
  j["final_energy"] = {{"elastic", energy.elastic},
                       {"kinetic", energy.kinetic},
                       {"magnetic", energy.magnetic},
                       {"gravity", energy.gravity}};
  j["emns"] = sim.emns().describe();
  j["field_workspace_warnings"] = sim.emns().workspace_warnings();
  // The currents (coil-driven systems; zeros for ideal fields): the largest coil current, the steps a limit cut
  // short and the field error that left at the control point (largest, and mean over those steps), the field
  // samples and steps outside the workspace the model is valid for.
  const SimulationTotals& t = sim.totals();
  j["coils"] = sim.emns().currents().size();
  j["max_current"] = t.max_current;
  j["saturated_steps"] = t.saturated_steps;
  j["saturation_field_error"] = {
      {"max", t.max_saturation_error},
      {"mean", t.saturated_steps > 0 ? t.saturation_error_sum / static_cast<double>(t.saturated_steps) : 0.0}};
  j["field_samples_outside_workspace"] = sim.emns().workspace_warnings();
  j["steps_outside_workspace"] = t.steps_outside_workspace;
  j["commands_outside_workspace"] = t.commands_outside_workspace;
  if (t.first_outside_time >= 0.0) {
    const Eigen::Vector3d& p = t.first_outside_position;
    j["first_outside_workspace"] = {{"time", t.first_outside_time}, {"position", {p.x(), p.y(), p.z()}}};
  }
  // Each environment mesh as it loaded: open boundaries (vessel inlets and outlets) are reported, not rejected.
  j["environment"] = nlohmann::json::array();
  for (const EnvironmentMeshReport& e : sim.environment_report()) {
    j["environment"].push_back({{"source", e.source},
                                {"triangles", e.mesh.triangles},
                                {"closed", e.mesh.closed()},
                                {"boundary_edges", e.mesh.boundary_edges},
                                {"open_boundaries", e.mesh.boundary_loops},
                                {"non_manifold_edges", e.mesh.non_manifold_edges},
                                {"inconsistent_edges", e.mesh.inconsistent_edges},
                                {"degenerate_triangles", e.mesh.degenerate_triangles}});
  }
  std::ofstream out = open(directory_ / "summary.json");
  out << j.dump(2) << "\n";
}

}  // namespace mcrsim
