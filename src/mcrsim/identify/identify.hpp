#pragma once
// Automatic calibration of simulation parameters against a tracked experiment: the recorded inputs are
// replayed open-loop in simulation for every candidate parameter set, the simulated tip is compared with
// the tracked tip by the Table II procedure (tip_comparison.hpp), and a bounded nonlinear least-squares
// solver (Ceres, Levenberg-Marquardt) minimises
//
//   objective = position_weight · mean_bins(e_pos²) + angle_weight · mean_bins(e_ang²)
//
// with e_pos the planar position error of a bin in millimetres and e_ang its angle error in degrees. The
// residual vector holds, per bin, the x and y position differences and the wrapped angle difference,
// scaled so that its squared norm is the objective.
//
// The Jacobian is taken by finite differences of whole simulations; the perturbed candidates of one
// Jacobian are simulated in parallel (over threads, and over the ranks of an MPI job), each with its own
// copy of the scene (and of its eMNS, which the simulation loop commands). Every candidate depends on its parameters
// only, and the solver itself runs on one thread, so the fit is the same for any number of jobs.
//
// Positive parameters (Young's moduli, remanence) are optimised as their logarithm, so that they stay
// positive and a step means the same relative change at any magnitude; friction and damping, which may be
// zero, are optimised as they are.
#include <Eigen/Core>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "mcrsim/analysis/tip_comparison.hpp"
#include "mcrsim/analysis/tip_series.hpp"
#include "mcrsim/scene/scene.hpp"
#include "mcrsim/sim/inputs.hpp"

namespace mcrsim::cluster {
class Session;
}  // namespace mcrsim::cluster

namespace mcrsim::analysis {

// A scene parsed once; every candidate simulation starts from a copy of it (a Scene is plain data: each
// Simulation builds its own eMNS).
class SceneSource {
 public:
  // Reads the file once; a bad scene throws its InputError here, before any fit starts.
  static SceneSource from_file(const std::filesystem::path& path);
  // `label` names the text in errors; relative paths inside resolve against `scene_dir`.
  static SceneSource from_yaml(const std::string& text, const std::string& label,
                               const std::filesystem::path& scene_dir);

  // A copy of the scene, for one candidate to modify.
  Scene make() const;
  // The scene as parsed once (for reading start values, sizes and the inputs path).
  const Scene& prototype() const { return prototype_; }

 private:
  SceneSource(const std::string& text, const std::string& label, const std::filesystem::path& scene_dir);
  Scene prototype_;
};

enum class ParameterKind {
  young_modulus,       // segments[i].young_modulus, Pa
  remanence,           // magnets[i].remanence, or magnets[*].remanence (all magnets together), T
  friction,            // contact.friction
  rayleigh_stiffness,  // damping.rayleigh_stiffness, s
  rayleigh_mass,       // damping.rayleigh_mass, 1/s
};

struct FitParameter {
  std::string name;  // as the user wrote it, e.g. "segments[1].young_modulus"
  std::string path;  // the scene key path (as `sweep --set` names it), e.g. "instrument.segments[1].young_modulus"
  ParameterKind kind = ParameterKind::young_modulus;
  int index = -1;  // segment or magnet index; -1 for scalars and for magnets[*]

  // Optimised as log(value): the value must stay positive.
  bool logarithmic() const { return kind == ParameterKind::young_modulus || kind == ParameterKind::remanence; }
};

// Names are the scene's key paths, as scene_overrides.hpp (and `sweep --set`) spell them:
// instrument.segments[i].young_modulus, instrument.magnets[i].remanence, instrument.magnets[*].remanence
// (every magnet together), contact.friction, instrument.damping.rayleigh_stiffness,
// instrument.damping.rayleigh_mass; "instrument." may be left out. An unknown
// name or an index the scene does not have is an InputError naming `source` (e.g. "--fit") and listing the
// accepted names.
FitParameter parse_fit_parameter(std::string_view name, const Scene& scene, const std::string& source);
std::vector<FitParameter> parse_fit_parameters(std::string_view comma_separated, const Scene& scene,
                                               const std::string& source);

// The parameter's value in a scene (for magnets[*], the first magnet's remanence).
double parameter_value(const Scene& scene, const FitParameter& parameter);
// Sets it (for magnets[*], every magnet's remanence).
void set_parameter_value(Scene& scene, const FitParameter& parameter, double value);

// The physically admissible range of a parameter, the default bounds of a fit.
Eigen::Vector2d default_bounds(const FitParameter& parameter);

struct FitSetup {
  FitParameter parameter;
  double start = 0.0;  // the start point of the fit
  double lower = 0.0;  // bounds, lower < start < upper (lower > 0 for logarithmic parameters)
  double upper = 0.0;
};

// The progress display's view of one solver iteration.
struct IdentifyProgress {
  int stage = 1;                     // see IdentifyOptions::stages
  int iteration = 0;                 // 0: the start point of the stage
  std::vector<double> values;        // the current parameters, SI units, in FitSetup order
  double objective = 0.0;            // see the file comment
  double mean_position_error = 0.0;  // Table II mean, m (at the current parameters)
  double mean_angle_error = 0.0;     // rad
  bool step_accepted = true;
  long simulations = 0;    // simulations run so far
  double wall_time = 0.0;  // s since the fit started
};

struct IdentifyOptions {
  std::vector<FitSetup> parameters;
  CompareOptions compare;        // window, sim-shift, resample period (Table II: 0.3 s), offset, way-points
  double position_weight = 1.0;  // per mm²
  double angle_weight = 1.0;     // per deg²
  int jobs = 0;                  // parallel simulations; 0: the hardware's threads
  int max_iterations = 50;       // solver iterations (per stage)
  // Stages of growing windows [t0, t0 + k (t1 - t0) / stages], k = 1 .. stages, each fit starting where the
  // last ended. A long record in which the tip snaps through (the field turning past the instrument) has
  // an objective with many local minima in the parameters; its first part has not, and each longer window
  // starts near its own minimum.
  int stages = 1;
  // Finite-difference step: in log(value) for logarithmic parameters (1e-3 = 0.1 %), relative to
  // max(|value|, typical scale) otherwise. Central differences, one-sided at a bound.
  double difference_step = 1e-3;
  double function_tolerance = 1e-8;                       // relative objective change that ends the fit
  double parameter_tolerance = 1e-8;                      // relative step that ends the fit
  std::function<void(const IdentifyProgress&)> progress;  // called at the start and after every iteration
};

// A candidate's match with the experiment.
struct CandidateErrors {
  double objective = 0.0;
  double mean_position_error = 0.0;  // m
  double mean_angle_error = 0.0;     // rad
  double rms_position_error = 0.0;   // m
  double rms_angle_error = 0.0;      // rad
  std::size_t bins = 0;
  ComparisonResult comparison;  // the full Table II comparison (bins, way-points)
};

struct FittedParameter {
  std::string name;
  double start = 0.0;
  double value = 0.0;
  double lower = 0.0;
  double upper = 0.0;
  bool at_bound = false;  // within 1e-6 (relative, in the optimised coordinate) of a bound
};

struct IdentifyResult {
  std::vector<FittedParameter> parameters;
  CandidateErrors start;
  CandidateErrors fit;
  int iterations = 0;           // solver iterations (accepted and rejected steps), all stages
  long simulations = 0;         // every simulated candidate, start point included
  long failed_simulations = 0;  // candidates whose simulation stopped with a SimulationError
  double wall_time = 0.0;       // s
  int jobs = 1;
  bool converged = false;   // a tolerance ended the (last stage's) fit, not the iteration limit or a failure
  std::string termination;  // the solver's own account
};

// Simulates `scene` under `inputs` from t = 0 for `duration` and returns the tip series (mcrsim tip.csv
// layout: t,x,y,z,qx,qy,qz,qw, one row per step and one at t = 0). Throws SimulationError on divergence.
TipSeries simulate_tip(const Scene& scene, const InputSchedule& inputs, double duration);

// The simulated time a comparison with `experiment` under `compare` needs.
double comparison_duration(const TipSeries& experiment, const CompareOptions& compare);

// Errors of one candidate: the scene's parameters set to `values` (in `options.parameters` order),
// simulated and compared with `experiment`.
CandidateErrors evaluate_candidate(const SceneSource& scene, const InputSchedule& inputs, const TipSeries& experiment,
                                   const IdentifyOptions& options, const std::vector<double>& values);

// Fits the parameters. Throws InputError for options that cannot apply (no parameters, a start outside
// its bounds, non-positive bounds of a logarithmic parameter, non-positive weights or jobs < 0) and
// SimulationError when the simulation at the start point fails. Candidates that fail during the fit are
// rejected steps.
IdentifyResult identify(const SceneSource& scene, const InputSchedule& inputs, const TipSeries& experiment,
                        const IdentifyOptions& options);

// The same over the ranks of an MPI job (cluster/task_farm.hpp): every rank calls it with the same
// arguments; the candidates of each Jacobian (and the line-search trials) are simulated over all ranks and
// their threads, rank 0 runs the solver and returns the result, the other ranks return an empty result.
// The fit is the same as identify()'s for any number of ranks.
IdentifyResult identify(const cluster::Session& session, const SceneSource& scene, const InputSchedule& inputs,
                        const TipSeries& experiment, const IdentifyOptions& options);

// {"parameters": [{"name", "start", "value", "lower", "upper", "at_bound", "change_percent"}],
//  "start": {errors}, "fit": {errors}, "iterations", "simulations", "failed_simulations", "wall_time_s",
//  "jobs", "converged", "termination"}; errors: {"objective", "mean_position_error_mm",
//  "mean_angle_error_deg", "rms_position_error_mm", "rms_angle_error_deg", "bins"}.
nlohmann::json to_json(const IdentifyResult& result);

}  // namespace mcrsim::analysis
