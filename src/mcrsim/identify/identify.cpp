#include "mcrsim/identify/identify.hpp"

#include <ceres/ceres.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <numbers>
#include <optional>
#include <sstream>
#include <thread>
#include <utility>

#include "mcrsim/cluster/task_farm.hpp"
#include "mcrsim/core/error.hpp"
#include "mcrsim/core/parallel_for.hpp"
#include "mcrsim/core/yaml_reader.hpp"
#include "mcrsim/scene/scene_overrides.hpp"
#include "mcrsim/sim/simulation.hpp"

namespace mcrsim::analysis {

namespace {

constexpr double kDegree = 180.0 / std::numbers::pi;

const char* const kParameterNames =
    "instrument.segments[i].young_modulus, instrument.magnets[i].remanence, instrument.magnets[*].remanence, "
    "contact.friction, instrument.damping.rayleigh_stiffness, instrument.damping.rayleigh_mass (the scene's key "
    "paths; 'instrument.' may be left out)";

// Scale of a parameter optimised as it is, for its finite-difference step when its value is near zero.
double typical_scale(ParameterKind kind) {
  switch (kind) {
    case ParameterKind::friction:
      return 0.01;
    case ParameterKind::rayleigh_stiffness:
      return 0.01;
    case ParameterKind::rayleigh_mass:
      return 1.0;
    default:
      return 1.0;
  }
}

// Onto [-pi, pi]: the signed angle between two pointing directions.
double wrap_angle(double a) { return std::remainder(a, 2.0 * std::numbers::pi); }

std::string number_text(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace

// ---------------------------------------------------------------------------------------------------------
// Scenes

SceneSource::SceneSource(const std::string& text, const std::string& label, const std::filesystem::path& scene_dir)
    : prototype_(parse_scene(YamlReader::from_string(text, label), scene_dir)) {}

SceneSource SceneSource::from_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), "", "a readable scene file (YAML)");
  std::ostringstream text;
  text << in.rdbuf();
  return SceneSource(text.str(), path.string(), path.parent_path());
}

SceneSource SceneSource::from_yaml(const std::string& text, const std::string& label,
                                   const std::filesystem::path& scene_dir) {
  return SceneSource(text, label, scene_dir);
}

Scene SceneSource::make() const { return prototype_; }

// ---------------------------------------------------------------------------------------------------------
// Parameters

FitParameter parse_fit_parameter(std::string_view name, const Scene& scene, const std::string& source) {
  const std::string text(name);
  const auto unknown = [&] {
    return InputError(source, text, std::string("a parameter name: one of ") + kParameterNames);
  };
  FitParameter p;
  p.name = text;
  // A scene key path (scene_overrides.hpp), "instrument." optional in front; [*] stands for every magnet.
  std::string path = text;
  const std::size_t star = path.find("[*]");
  const bool all = star != std::string::npos;
  if (all) path.replace(star, 3, "[0]");
  std::vector<KeyPathStep> steps;
  try {
    steps = parse_key_path(path, source);
  } catch (const InputError&) {
    throw unknown();
  }
  if (steps.size() > 1 && steps[0].key == "instrument") steps.erase(steps.begin());
  const auto key = [&](std::size_t i) { return i < steps.size() ? steps[i].key : std::string("#"); };
  if (steps.size() == 3 && steps[1].is_index() && (key(0) == "segments" || key(0) == "magnets")) {
    const std::string list = key(0);
    const std::string field = key(2);
    const std::size_t count = list == "segments" ? scene.instrument.segments.size() : scene.instrument.magnets.size();
    if (list == "segments" && field == "young_modulus" && !all) {
      p.kind = ParameterKind::young_modulus;
    } else if (list == "magnets" && field == "remanence") {
      p.kind = ParameterKind::remanence;
    } else {
      throw unknown();
    }
    if (all) {
      if (count == 0) throw InputError(source, text, "a scene with magnets (this one has none)");
      p.index = -1;
      p.path = "instrument.magnets[*].remanence";
      return p;
    }
    if (steps[1].index >= count) {
      throw InputError(source, text,
                       "an index below " + std::to_string(count) + " (the scene has " + std::to_string(count) + " " +
                           list + ", counted from 0 at the proximal end for segments and in file order for magnets)");
    }
    p.index = static_cast<int>(steps[1].index);
    p.path = "instrument." + list + "[" + std::to_string(p.index) + "]." + field;
    return p;
  }
  if (!all && steps.size() == 2 && key(0) == "contact" && key(1) == "friction") {
    p.kind = ParameterKind::friction;
    p.path = "contact.friction";
    return p;
  }
  if (!all && steps.size() == 2 && key(0) == "damping" &&
      (key(1) == "rayleigh_stiffness" || key(1) == "rayleigh_mass")) {
    p.kind = key(1) == "rayleigh_stiffness" ? ParameterKind::rayleigh_stiffness : ParameterKind::rayleigh_mass;
    p.path = "instrument.damping." + key(1);
    return p;
  }
  throw unknown();
}

std::vector<FitParameter> parse_fit_parameters(std::string_view comma_separated, const Scene& scene,
                                               const std::string& source) {
  std::vector<FitParameter> out;
  std::size_t begin = 0;
  while (begin <= comma_separated.size()) {
    const std::size_t end = std::min(comma_separated.find(',', begin), comma_separated.size());
    std::string_view item = comma_separated.substr(begin, end - begin);
    while (!item.empty() && item.front() == ' ') item.remove_prefix(1);
    while (!item.empty() && item.back() == ' ') item.remove_suffix(1);
    if (item.empty())
      throw InputError(source, std::string(comma_separated), "a comma-separated list of parameter names");
    FitParameter p = parse_fit_parameter(item, scene, source);
    for (const FitParameter& q : out) {
      if (q.kind == p.kind && (q.index == p.index || q.index == -1 || p.index == -1)) {
        throw InputError(source, p.name, "each parameter once (it overlaps " + q.name + ")");
      }
    }
    out.push_back(std::move(p));
    begin = end + 1;
  }
  return out;
}

double parameter_value(const Scene& scene, const FitParameter& p) {
  const auto i = static_cast<std::size_t>(std::max(p.index, 0));
  switch (p.kind) {
    case ParameterKind::young_modulus:
      return scene.instrument.segments.at(i).young_modulus;
    case ParameterKind::remanence:
      return scene.instrument.magnets.at(i).remanence;
    case ParameterKind::friction:
      return scene.contact.friction;
    case ParameterKind::rayleigh_stiffness:
      return scene.solver.rayleigh_stiffness;
    case ParameterKind::rayleigh_mass:
      return scene.solver.rayleigh_mass;
  }
  return 0.0;
}

void set_parameter_value(Scene& scene, const FitParameter& p, double value) {
  switch (p.kind) {
    case ParameterKind::young_modulus:
      scene.instrument.segments.at(static_cast<std::size_t>(p.index)).young_modulus = value;
      return;
    case ParameterKind::remanence:
      if (p.index < 0) {
        for (MagnetSpec& magnet : scene.instrument.magnets) magnet.remanence = value;
      } else {
        scene.instrument.magnets.at(static_cast<std::size_t>(p.index)).remanence = value;
      }
      return;
    case ParameterKind::friction:
      scene.contact.friction = value;
      return;
    case ParameterKind::rayleigh_stiffness:
      scene.solver.rayleigh_stiffness = value;
      return;
    case ParameterKind::rayleigh_mass:
      scene.solver.rayleigh_mass = value;
      return;
  }
}

Eigen::Vector2d default_bounds(const FitParameter& p) {
  // The scene reader's admissible ranges.
  switch (p.kind) {
    case ParameterKind::young_modulus:
      return {1e3, 1e12};
    case ParameterKind::remanence:
      return {1e-3, 2.5};
    case ParameterKind::friction:
      return {0.0, 2.0};
    case ParameterKind::rayleigh_stiffness:
      return {0.0, 100.0};
    case ParameterKind::rayleigh_mass:
      return {0.0, 1e4};
  }
  return {0.0, 0.0};
}

// ---------------------------------------------------------------------------------------------------------
// One candidate

TipSeries simulate_tip(const Scene& scene, const InputSchedule& inputs, double duration) {
  Simulation sim(scene, inputs);
  const long steps = std::max(1L, static_cast<long>(std::ceil(duration / scene.time_step - 1e-9)));
  TipSeries series;
  series.format = TipSeriesFormat::mcrsim_tip;
  series.source = "simulation of " + scene.name;
  series.samples.resize(steps + 1, 8);
  // Step k is recorded at k dt, as tip.csv writes it (rounded), not at the sum of k time steps: that sum
  // drifts past k dt by round-off (100 steps of 0.04 s end at 4.000000000000003 s), and a step just past
  // the comparison window's end would drop out of the last bin.
  auto record = [&](long row) {
    const Eigen::Vector3d& p = sim.state().position.back();
    const Eigen::Quaterniond& q = sim.state().orientation.back();
    series.samples.row(row) << static_cast<double>(row) * scene.time_step, p.x(), p.y(), p.z(), q.x(), q.y(), q.z(),
        q.w();
  };
  record(0);
  for (long k = 1; k <= steps; ++k) {
    sim.step();
    record(k);
  }
  return series;
}

double comparison_duration(const TipSeries& experiment, const CompareOptions& compare) {
  if (experiment.size() < 2) {
    throw InputError(experiment.source, "", "a tracked trajectory with at least two samples");
  }
  const Eigen::Vector2d window = compare.window.value_or(Eigen::Vector2d(
      experiment.samples(0, tip_column::time), experiment.samples(experiment.size() - 1, tip_column::time)));
  const double duration = window.y() - window.x() + compare.sim_shift;
  if (!(duration > 0.0)) {
    throw InputError("command line", "--window",
                     "a window (plus sim-shift) of positive length, got " + number_text(duration) + " s");
  }
  return duration;
}

namespace {

struct Outcome {
  bool ok = false;
  std::string failure;  // the SimulationError's message
  Eigen::VectorXd residual;
  CandidateErrors errors;
};

// Residual vector of a comparison (see the header) and the errors it sums to.
Outcome outcome_of(ComparisonResult comparison, const IdentifyOptions& options) {
  Outcome out;
  out.ok = true;
  const auto n = static_cast<Eigen::Index>(comparison.bins.size());
  out.residual.resize(3 * n);
  const double scale_position = std::sqrt(options.position_weight / static_cast<double>(std::max<Eigen::Index>(n, 1)));
  const double scale_angle = std::sqrt(options.angle_weight / static_cast<double>(std::max<Eigen::Index>(n, 1)));
  double sum_position2 = 0.0;
  double sum_angle2 = 0.0;
  for (Eigen::Index b = 0; b < n; ++b) {
    const PairedBin& bin = comparison.bins[static_cast<std::size_t>(b)];
    const Eigen::Vector2d d = 1e3 * (bin.simulation.position - bin.experiment.position);
    const double a = kDegree * wrap_angle(bin.simulation.angle - bin.experiment.angle);
    out.residual.segment<3>(3 * b) << scale_position * d.x(), scale_position * d.y(), scale_angle * a;
    sum_position2 += bin.position_error * bin.position_error;
    sum_angle2 += bin.angle_error * bin.angle_error;
  }
  CandidateErrors& e = out.errors;
  e.objective = out.residual.squaredNorm();
  e.mean_position_error = comparison.mean_position_error;
  e.mean_angle_error = comparison.mean_angle_error;
  e.rms_position_error = n > 0 ? std::sqrt(sum_position2 / static_cast<double>(n)) : 0.0;
  e.rms_angle_error = n > 0 ? std::sqrt(sum_angle2 / static_cast<double>(n)) : 0.0;
  e.bins = comparison.bins.size();
  e.comparison = std::move(comparison);
  return out;
}

// One candidate's simulation, on whichever rank and thread: the duration and the parameter values in, the
// simulated tip series (or why the simulation stopped) out.
cluster::Bytes simulate_task(const SceneSource& source, const InputSchedule& inputs,
                             const std::vector<FitSetup>& parameters, const cluster::Bytes& input) {
  cluster::Reader in(input);
  const auto duration = in.get<double>();
  const std::vector<double> values = in.get_doubles();
  Scene scene = source.make();
  for (std::size_t i = 0; i < values.size(); ++i) set_parameter_value(scene, parameters[i].parameter, values[i]);
  try {
    const TipSeries t = simulate_tip(scene, inputs, duration);
    cluster::Writer out;
    out.put(true).put(static_cast<std::int32_t>(t.format)).put_string(t.source);
    out.put<std::int64_t>(t.samples.rows()).put<std::int64_t>(t.samples.cols());
    out.put_doubles(t.samples.data(), static_cast<std::size_t>(t.samples.size()));
    return out.take();
  } catch (const SimulationError& e) {
    return cluster::Writer().put(false).put_string(e.what()).take();
  }
}

// Simulates candidates; shared by the cost function and the progress display.
class CandidateEvaluator {
 public:
  CandidateEvaluator(const SceneSource& scene, const InputSchedule& inputs, const TipSeries& experiment,
                     const IdentifyOptions& options)
      : scene_(scene),
        inputs_(inputs),
        experiment_(experiment),
        options_(options),
        duration_(comparison_duration(experiment, options.compare) + scene.prototype().time_step) {}

  // Parameters in SI units, in options.parameters order.
  Outcome simulate(const std::vector<double>& values) const {
    return outcome(simulate_task(scene_, inputs_, options_.parameters, task(values)));
  }

  // A candidate as a task of the farm (cluster/task_farm.hpp), and its outcome from the task's result.
  cluster::Bytes task(const std::vector<double>& values) const {
    return cluster::Writer().put(duration_).put_doubles(values.data(), values.size()).take();
  }
  Outcome outcome(const cluster::Bytes& result) const {
    ++simulations_;
    cluster::Reader in(result);
    if (!in.get<bool>()) {
      ++failures_;
      Outcome failed;
      failed.failure = in.get_string();
      return failed;
    }
    TipSeries simulated;
    simulated.format = static_cast<TipSeriesFormat>(in.get<std::int32_t>());
    simulated.source = in.get_string();
    const auto rows = static_cast<Eigen::Index>(in.get<std::int64_t>());
    const auto cols = static_cast<Eigen::Index>(in.get<std::int64_t>());
    const std::vector<double> samples = in.get_doubles();
    simulated.samples = Eigen::Map<const Eigen::MatrixXd>(samples.data(), rows, cols);
    return outcome_of(compare_tip_series(experiment_, simulated, options_.compare), options_);
  }

  long simulations() const { return simulations_.load(); }
  long failures() const { return failures_.load(); }

 private:
  const SceneSource& scene_;
  const InputSchedule& inputs_;
  const TipSeries& experiment_;
  const IdentifyOptions& options_;
  double duration_;
  mutable std::atomic<long> simulations_{0};
  mutable std::atomic<long> failures_{0};
};

// Maps the optimised coordinates u to parameter values and back.
struct Coordinates {
  std::vector<bool> logarithmic;
  std::vector<double> step;  // finite-difference step in u

  double to_value(std::size_t i, double u) const { return logarithmic[i] ? std::exp(u) : u; }
  double to_u(std::size_t i, double value) const { return logarithmic[i] ? std::log(value) : value; }
  std::vector<double> values(const double* u) const {
    std::vector<double> v(logarithmic.size());
    for (std::size_t i = 0; i < v.size(); ++i) v[i] = to_value(i, u[i]);
    return v;
  }
};

// Results of every point simulated so far, by exact coordinates: the solver asks for the Jacobian at a
// point whose residual it has just evaluated, and the progress display reads the current point's errors.
class OutcomeCache {
 public:
  std::shared_ptr<const Outcome> find(const std::vector<double>& u) const {
    const std::lock_guard<std::mutex> lock(mutex_);
    const auto it = outcomes_.find(u);
    return it == outcomes_.end() ? nullptr : it->second;
  }
  void insert(const std::vector<double>& u, std::shared_ptr<const Outcome> outcome) {
    const std::lock_guard<std::mutex> lock(mutex_);
    outcomes_.emplace(u, std::move(outcome));
  }

 private:
  mutable std::mutex mutex_;
  std::map<std::vector<double>, std::shared_ptr<const Outcome>> outcomes_;
};

class SimulationCost final : public ceres::CostFunction {
 public:
  SimulationCost(const CandidateEvaluator& evaluator, const Coordinates& coordinates, OutcomeCache& cache,
                 std::vector<double> lower_u, std::vector<double> upper_u, int residuals, int jobs,
                 cluster::TaskFarm* farm)
      : evaluator_(evaluator),
        coordinates_(coordinates),
        cache_(cache),
        lower_u_(std::move(lower_u)),
        upper_u_(std::move(upper_u)),
        jobs_(jobs),
        farm_(farm) {
    set_num_residuals(residuals);
    mutable_parameter_block_sizes()->push_back(static_cast<int>(lower_u_.size()));
  }

  // Evaluates (and caches) a set of points in parallel.
  std::vector<std::shared_ptr<const Outcome>> outcomes(const std::vector<std::vector<double>>& points) const {
    std::vector<std::shared_ptr<const Outcome>> out(points.size());
    std::vector<std::size_t> missing;
    for (std::size_t k = 0; k < points.size(); ++k) {
      out[k] = cache_.find(points[k]);
      if (!out[k]) missing.push_back(k);
    }
    const auto keep = [&](std::size_t j, Outcome evaluated) {
      const std::size_t k = missing[j];
      auto outcome = std::make_shared<Outcome>(std::move(evaluated));
      if (outcome->ok && outcome->residual.size() != num_residuals()) {
        outcome->ok = false;
        outcome->failure = "the comparison paired a different number of bins";
      }
      cache_.insert(points[k], outcome);
      out[k] = std::move(outcome);
    };
    if (farm_ != nullptr) {
      // Over the ranks of an MPI job: rank 0 compares what the ranks simulated.
      std::vector<cluster::Bytes> tasks;
      for (const std::size_t k : missing) tasks.push_back(evaluator_.task(coordinates_.values(points[k].data())));
      farm_->run(tasks, [&](std::size_t j, cluster::Bytes result) { keep(j, evaluator_.outcome(result)); });
    } else {
      parallel_for(missing.size(), jobs_, [&](std::size_t j) {
        keep(j, evaluator_.simulate(coordinates_.values(points[missing[j]].data())));
      });
    }
    return out;
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const std::size_t n = lower_u_.size();
    const std::vector<double> u(parameters[0], parameters[0] + n);
    const bool want_jacobian = jacobians != nullptr && jacobians[0] != nullptr;

    // 1. The points: the centre, then for each coordinate its forward and backward neighbours that lie
    //    inside the bounds (both when the box is narrower than the step).
    std::vector<std::vector<double>> points{u};
    std::vector<std::pair<int, int>> neighbours(n, {-1, -1});  // indices into points: (plus, minus)
    if (want_jacobian) {
      for (std::size_t i = 0; i < n; ++i) {
        const double h = coordinates_.step[i];
        bool plus = u[i] + h <= upper_u_[i];
        bool minus = u[i] - h >= lower_u_[i];
        if (!plus && !minus) plus = minus = true;
        if (plus) {
          neighbours[i].first = static_cast<int>(points.size());
          points.push_back(u);
          points.back()[i] += h;
        }
        if (minus) {
          neighbours[i].second = static_cast<int>(points.size());
          points.push_back(u);
          points.back()[i] -= h;
        }
      }
    }

    // 2. Simulate them together.
    const std::vector<std::shared_ptr<const Outcome>> results = outcomes(points);
    if (!results[0]->ok) return false;
    const Eigen::VectorXd& r0 = results[0]->residual;
    Eigen::Map<Eigen::VectorXd>(residuals, num_residuals()) = r0;
    if (!want_jacobian) return true;

    // 3. Differences: central where both neighbours simulated, one-sided where only one did.
    Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> jacobian(
        jacobians[0], num_residuals(), static_cast<Eigen::Index>(n));
    for (std::size_t i = 0; i < n; ++i) {
      const double h = coordinates_.step[i];
      const Outcome* plus =
          neighbours[i].first >= 0 ? results[static_cast<std::size_t>(neighbours[i].first)].get() : nullptr;
      const Outcome* minus =
          neighbours[i].second >= 0 ? results[static_cast<std::size_t>(neighbours[i].second)].get() : nullptr;
      if (plus != nullptr && !plus->ok) plus = nullptr;
      if (minus != nullptr && !minus->ok) minus = nullptr;
      const auto col = static_cast<Eigen::Index>(i);
      if (plus != nullptr && minus != nullptr) {
        jacobian.col(col) = (plus->residual - minus->residual) / (2.0 * h);
      } else if (plus != nullptr) {
        jacobian.col(col) = (plus->residual - r0) / h;
      } else if (minus != nullptr) {
        jacobian.col(col) = (r0 - minus->residual) / h;
      } else {
        return false;
      }
    }
    return true;
  }

 private:
  const CandidateEvaluator& evaluator_;
  const Coordinates& coordinates_;
  OutcomeCache& cache_;
  std::vector<double> lower_u_, upper_u_;
  int jobs_;
  cluster::TaskFarm* farm_;  // null: this process's threads only
};

class ProgressCallback final : public ceres::IterationCallback {
 public:
  ProgressCallback(const IdentifyOptions& options, const Coordinates& coordinates, const OutcomeCache& cache,
                   const CandidateEvaluator& evaluator, const std::vector<double>& u,
                   std::chrono::steady_clock::time_point start, int stage, long simulations_before)
      : options_(options),
        coordinates_(coordinates),
        cache_(cache),
        evaluator_(evaluator),
        u_(u),
        start_(start),
        stage_(stage),
        simulations_before_(simulations_before) {}

  ceres::CallbackReturnType operator()(const ceres::IterationSummary& summary) override {
    IdentifyProgress p;
    p.stage = stage_;
    p.iteration = summary.iteration;
    p.values = coordinates_.values(u_.data());
    p.objective = 2.0 * summary.cost;
    p.step_accepted = summary.step_is_successful;
    if (const auto outcome = cache_.find(u_); outcome && outcome->ok) {
      p.mean_position_error = outcome->errors.mean_position_error;
      p.mean_angle_error = outcome->errors.mean_angle_error;
    }
    p.simulations = simulations_before_ + evaluator_.simulations();
    p.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    options_.progress(p);
    return ceres::SOLVER_CONTINUE;
  }

 private:
  const IdentifyOptions& options_;
  const Coordinates& coordinates_;
  const OutcomeCache& cache_;
  const CandidateEvaluator& evaluator_;
  const std::vector<double>& u_;  // the solver's parameter block, updated every iteration
  std::chrono::steady_clock::time_point start_;
  int stage_;
  long simulations_before_;
};

// Threads of this process: --jobs, 0 meaning the hardware's.
int job_count(const IdentifyOptions& options) {
  return options.jobs > 0 ? options.jobs : static_cast<int>(std::max(1U, std::thread::hardware_concurrency()));
}

void check_options(const IdentifyOptions& options) {
  const std::string where = "command line";
  if (options.parameters.empty()) throw InputError(where, "--fit", "at least one parameter to fit");
  for (const FitSetup& s : options.parameters) {
    if (!(s.lower < s.upper)) {
      throw InputError(where, "--bounds",
                       s.parameter.name + ": lower < upper, got " + number_text(s.lower) + ":" + number_text(s.upper));
    }
    if (s.parameter.logarithmic() && !(s.lower > 0.0)) {
      throw InputError(where, "--bounds", s.parameter.name + ": a positive lower bound, got " + number_text(s.lower));
    }
    const Eigen::Vector2d admissible = default_bounds(s.parameter);
    if (s.lower < admissible.x() || s.upper > admissible.y()) {
      throw InputError(where, "--bounds",
                       s.parameter.name + ": bounds within " + number_text(admissible.x()) + ":" +
                           number_text(admissible.y()) + ", got " + number_text(s.lower) + ":" + number_text(s.upper));
    }
    if (!(s.start >= s.lower && s.start <= s.upper)) {
      throw InputError(where, "--start",
                       s.parameter.name + ": a start within its bounds " + number_text(s.lower) + ":" +
                           number_text(s.upper) + ", got " + number_text(s.start));
    }
  }
  if (!(options.position_weight >= 0.0) || !(options.angle_weight >= 0.0) ||
      !(options.position_weight + options.angle_weight > 0.0)) {
    throw InputError(where, "--position-weight/--angle-weight", "non-negative weights, not both zero");
  }
  if (options.jobs < 0) throw InputError(where, "--jobs", "a number of jobs >= 0 (0: all hardware threads)");
  if (options.stages < 1 || options.stages > 100) throw InputError(where, "--stages", "a number of stages 1 .. 100");
  if (options.max_iterations < 1) throw InputError(where, "--max-iterations", "at least 1");
  if (!(options.difference_step > 0.0 && options.difference_step < 0.5)) {
    throw InputError(where, "--difference-step", "a step between 0 and 0.5");
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------------------------
// The fit

CandidateErrors evaluate_candidate(const SceneSource& scene, const InputSchedule& inputs, const TipSeries& experiment,
                                   const IdentifyOptions& options, const std::vector<double>& values) {
  const CandidateEvaluator evaluator(scene, inputs, experiment, options);
  Outcome outcome = evaluator.simulate(values);
  if (!outcome.ok) throw SimulationError(outcome.failure);
  return std::move(outcome.errors);
}

namespace {

// One least-squares fit on the window of `options.compare`, from the parameters' start values.
IdentifyResult fit_window(const SceneSource& scene, const InputSchedule& inputs, const TipSeries& experiment,
                          const IdentifyOptions& options, std::chrono::steady_clock::time_point start_time, int stage,
                          long simulations_before, cluster::TaskFarm* farm) {
  const std::size_t n = options.parameters.size();
  const int jobs = job_count(options);

  // 1. Coordinates, bounds and finite-difference steps.
  Coordinates coordinates;
  std::vector<double> u(n), lower_u(n), upper_u(n);
  for (std::size_t i = 0; i < n; ++i) {
    const FitSetup& s = options.parameters[i];
    coordinates.logarithmic.push_back(s.parameter.logarithmic());
    u[i] = coordinates.to_u(i, s.start);
    lower_u[i] = coordinates.to_u(i, s.lower);
    upper_u[i] = coordinates.to_u(i, s.upper);
    coordinates.step.push_back(s.parameter.logarithmic()
                                   ? options.difference_step
                                   : options.difference_step *
                                         std::max(std::abs(s.start), typical_scale(s.parameter.kind)));
  }

  // 2. The start point fixes the number of residuals; its failure ends the fit before it starts.
  const CandidateEvaluator evaluator(scene, inputs, experiment, options);
  OutcomeCache cache;
  auto start_outcome = std::make_shared<Outcome>(evaluator.simulate(coordinates.values(u.data())));
  if (!start_outcome->ok) {
    throw SimulationError("the simulation at the start point failed: " + start_outcome->failure);
  }
  cache.insert(u, start_outcome);
  const int residuals = static_cast<int>(start_outcome->residual.size());

  // 3. Bounded Levenberg-Marquardt on the residual vector.
  ceres::Problem::Options problem_options;
  problem_options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  SimulationCost cost(evaluator, coordinates, cache, lower_u, upper_u, residuals, jobs, farm);
  problem.AddResidualBlock(&cost, nullptr, u.data());
  for (std::size_t i = 0; i < n; ++i) {
    problem.SetParameterLowerBound(u.data(), static_cast<int>(i), lower_u[i]);
    problem.SetParameterUpperBound(u.data(), static_cast<int>(i), upper_u[i]);
  }
  ceres::Solver::Options solver_options;
  solver_options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  solver_options.linear_solver_type = ceres::DENSE_QR;
  solver_options.max_num_iterations = options.max_iterations;
  solver_options.function_tolerance = options.function_tolerance;
  solver_options.parameter_tolerance = options.parameter_tolerance;
  solver_options.gradient_tolerance = 1e-12;
  solver_options.num_threads = 1;  // the parallelism is in the candidates' simulations
  solver_options.logging_type = ceres::SILENT;
  solver_options.minimizer_progress_to_stdout = false;
  std::optional<ProgressCallback> callback;
  if (options.progress) {
    callback.emplace(options, coordinates, cache, evaluator, u, start_time, stage, simulations_before);
    solver_options.update_state_every_iteration = true;
    solver_options.callbacks.push_back(&*callback);
  }
  ceres::Solver::Summary summary;
  ceres::Solve(solver_options, &problem, &summary);

  // 4. The report.
  IdentifyResult result;
  for (std::size_t i = 0; i < n; ++i) {
    const FitSetup& s = options.parameters[i];
    FittedParameter f;
    f.name = s.parameter.name;
    f.start = s.start;
    f.value = coordinates.to_value(i, u[i]);
    f.lower = s.lower;
    f.upper = s.upper;
    const double tolerance = 1e-6 * std::max({1.0, std::abs(lower_u[i]), std::abs(upper_u[i])});
    f.at_bound = std::abs(u[i] - lower_u[i]) <= tolerance || std::abs(u[i] - upper_u[i]) <= tolerance;
    result.parameters.push_back(f);
  }
  result.start = start_outcome->errors;
  std::shared_ptr<const Outcome> final_outcome = cost.outcomes({u})[0];
  if (!final_outcome->ok) {
    // Only reachable when the solver ends on a failed point, which it never accepts; stay at the start.
    final_outcome = start_outcome;
  }
  result.fit = final_outcome->errors;
  result.iterations = summary.num_successful_steps + summary.num_unsuccessful_steps;
  result.simulations = evaluator.simulations();
  result.failed_simulations = evaluator.failures();
  result.jobs = jobs;
  result.converged = summary.termination_type == ceres::CONVERGENCE;
  result.termination = summary.message;
  result.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count();
  return result;
}

}  // namespace

namespace {

IdentifyResult identify_with(const SceneSource& scene, const InputSchedule& inputs, const TipSeries& experiment,
                             const IdentifyOptions& options, cluster::TaskFarm* farm) {
  const auto start_time = std::chrono::steady_clock::now();
  check_options(options);
  if (options.stages == 1) return fit_window(scene, inputs, experiment, options, start_time, 1, 0, farm);

  // Growing windows, each fit starting where the last one ended.
  comparison_duration(experiment, options.compare);  // checks the window
  const Eigen::Vector2d window = options.compare.window.value_or(Eigen::Vector2d(
      experiment.samples(0, tip_column::time), experiment.samples(experiment.size() - 1, tip_column::time)));
  IdentifyOptions stage_options = options;
  IdentifyResult total;
  for (int stage = 1; stage <= options.stages; ++stage) {
    stage_options.compare.window =
        Eigen::Vector2d(window.x(), window.x() + (window.y() - window.x()) * stage / options.stages);
    const IdentifyResult r =
        fit_window(scene, inputs, experiment, stage_options, start_time, stage, total.simulations, farm);
    for (std::size_t i = 0; i < r.parameters.size(); ++i) stage_options.parameters[i].start = r.parameters[i].value;
    total.iterations += r.iterations;
    total.simulations += r.simulations;
    total.failed_simulations += r.failed_simulations;
    total.parameters = r.parameters;
    total.fit = r.fit;
    total.jobs = r.jobs;
    total.converged = r.converged;
    total.termination = r.termination;
    if (stage == 1) total.start = r.start;  // replaced below by the start's errors on the whole window
  }
  for (std::size_t i = 0; i < total.parameters.size(); ++i) total.parameters[i].start = options.parameters[i].start;
  std::vector<double> start_values;
  for (const FitSetup& s : options.parameters) start_values.push_back(s.start);
  try {
    total.start = evaluate_candidate(scene, inputs, experiment, options, start_values);
  } catch (const SimulationError&) {
    ++total.failed_simulations;  // the start fits the first window only; its errors stay those of stage 1
  }
  ++total.simulations;
  total.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count();
  return total;
}

}  // namespace

IdentifyResult identify(const SceneSource& scene, const InputSchedule& inputs, const TipSeries& experiment,
                        const IdentifyOptions& options) {
  return identify_with(scene, inputs, experiment, options, nullptr);
}

IdentifyResult identify(const cluster::Session& session, const SceneSource& scene, const InputSchedule& inputs,
                        const TipSeries& experiment, const IdentifyOptions& options) {
  if (!session.distributed()) return identify(scene, inputs, experiment, options);
  cluster::check_on_all_ranks(session, [&] {
    check_options(options);
    comparison_duration(experiment, options.compare);
  });
  const cluster::Work work = [&](const cluster::Bytes& input) {
    return simulate_task(scene, inputs, options.parameters, input);
  };
  if (session.rank() != 0) {
    cluster::serve(session, work, job_count(options));
    return {};
  }
  cluster::TaskFarm farm(session, work, job_count(options));
  return identify_with(scene, inputs, experiment, options, &farm);
}

namespace {
nlohmann::json errors_json(const CandidateErrors& e) {
  return {{"objective", e.objective},
          {"mean_position_error_mm", 1e3 * e.mean_position_error},
          {"mean_angle_error_deg", kDegree * e.mean_angle_error},
          {"rms_position_error_mm", 1e3 * e.rms_position_error},
          {"rms_angle_error_deg", kDegree * e.rms_angle_error},
          {"bins", e.bins}};
}
}  // namespace

nlohmann::json to_json(const IdentifyResult& result) {
  nlohmann::json parameters = nlohmann::json::array();
  for (const FittedParameter& p : result.parameters) {
    parameters.push_back({{"name", p.name},
                          {"start", p.start},
                          {"value", p.value},
                          {"lower", p.lower},
                          {"upper", p.upper},
                          {"at_bound", p.at_bound},
                          {"change_percent", p.start != 0.0 ? 100.0 * (p.value / p.start - 1.0) : 0.0}});
  }
  return {{"parameters", parameters},          {"start", errors_json(result.start)},
          {"fit", errors_json(result.fit)},    {"iterations", result.iterations},
          {"simulations", result.simulations}, {"failed_simulations", result.failed_simulations},
          {"wall_time_s", result.wall_time},   {"jobs", result.jobs},
          {"converged", result.converged},     {"termination", result.termination}};
}

}  // namespace mcrsim::analysis
