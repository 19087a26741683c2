#include "navigation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "mcrsim/anatomy/dimensions.hpp"
#include "mcrsim/core/error.hpp"
#include "mcrsim/sim/autopilot.hpp"

namespace mcrsim::python {

namespace {
const anatomy::Target& find_target(const anatomy::Anatomy& a, const std::string& name, const std::string& label) {
  try {
    return a.target(name);
  } catch (const std::out_of_range&) {
    std::string names;
    for (const anatomy::Target& t : a.targets) names += (names.empty() ? "" : ", ") + t.name();
    throw InputError(label, "target", "a target of " + a.name + " (" + names + "), not '" + name + "'");
  }
}
}  // namespace

NavigationTask::NavigationTask(SceneSource source, NavigationSettings settings, Randomization randomization)
    : source_(std::move(source)),
      settings_(std::move(settings)),
      randomization_(randomization),
      target_(anatomy::Target::ball("", Eigen::Vector3d::Zero(), 0.0)) {
  const Scene scene = parse(source_);
  if (scene.anatomy.empty()) {
    throw InputError(source_.label, "task.anatomy", "a task with a generated anatomy for the navigation environment");
  }
  if (settings_.target.empty()) settings_.target = scene.target;
  if (settings_.target.empty()) throw InputError(source_.label, "task.target", "a target (task.target, or target=...)");
  anatomy_name_ = scene.anatomy;
  if (randomization_.anatomy_variants > 0 && !anatomy::is_variable(anatomy_name_)) {
    throw InputError(source_.label, "task.anatomy",
                     "a vessel anatomy (aortic_arch, ica_aneurysm) for anatomy randomisation; '" + anatomy_name_ +
                         "' is a machined phantom of fixed dimensions");
  }
  use_anatomy(0);
  const double b0 = scene.initial_field.norm();
  nominal_.field_magnitude = settings_.field_magnitude > 0.0 ? settings_.field_magnitude : (b0 > 0.0 ? b0 : 0.02);
  nominal_.friction = scene.contact.friction;
  const Eigen::Vector3d d0 = b0 > 0.0 ? Eigen::Vector3d(scene.initial_field / b0) : Eigen::Vector3d::UnitZ();
  initial_frame_ = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), d0);
  frame_ = initial_frame_;
  parameters_ = nominal_;
  build(nominal_);
}

void NavigationTask::use_anatomy(int variant) {
  if (variant == anatomy_variant_) return;
  anatomy_ = shared_anatomy(anatomy_name_, variant);
  target_ = find_target(*anatomy_, settings_.target, source_.label);
  try {
    path_ = target_path(*anatomy_, settings_.target);
  } catch (const std::exception& e) {
    throw InputError(source_.label, "target", std::string("a target the path can reach: ") + e.what());
  }
  anatomy_variant_ = variant;
}

void NavigationTask::build(const EpisodeParameters& p) {
  use_anatomy(p.anatomy_variant);
  Scene scene = parse(source_);
  for (SegmentSpec& s : scene.instrument.segments) s.young_modulus *= p.stiffness_scale;
  for (MagnetSpec& m : scene.instrument.magnets) m.remanence *= p.remanence_scale;
  scene.contact.friction = p.friction;
  sim_ = std::make_shared<Simulation>(scene, InputSchedule::constant(scene.initial_field), anatomy_.get());
  initial_ = sim_->save_state();
}

double NavigationTask::uniform(double lo, double hi) {
  // 53 random bits to [0, 1): the same numbers on every platform (unlike std::uniform_real_distribution).
  const double u = static_cast<double>(random_() >> 11) * 0x1.0p-53;
  return lo + u * (hi - lo);
}

void NavigationTask::reset(std::optional<std::uint64_t> seed, std::optional<EpisodeParameters> parameters,
                           std::optional<Randomization> randomization) {
  if (seed) {
    random_.seed(*seed);
    seeded_ = true;
  } else if (!seeded_) {
    random_.seed(std::random_device{}());
    seeded_ = true;
  }
  const Randomization& r = randomization ? *randomization : randomization_;
  // Every reset draws five numbers, whether or not a range is open, so that episodes stay in step.
  EpisodeParameters p = nominal_;
  p.stiffness_scale = uniform(1.0 - r.stiffness, 1.0 + r.stiffness);
  p.remanence_scale = uniform(1.0 - r.remanence, 1.0 + r.remanence);
  p.field_magnitude = nominal_.field_magnitude * uniform(1.0 - r.field, 1.0 + r.field);
  const double f = uniform(0.0, 1.0);
  if (r.friction_min <= r.friction_max) p.friction = r.friction_min + f * (r.friction_max - r.friction_min);
  const std::uint64_t pick = random_();
  if (r.anatomy_variants > 0)
    p.anatomy_variant = 1 + static_cast<int>(pick % static_cast<std::uint64_t>(r.anatomy_variants));
  if (parameters) p = *parameters;
  if (p.anatomy_variant < 0 || (p.anatomy_variant > 0 && !anatomy::is_variable(anatomy_name_))) {
    throw std::invalid_argument(
        "anatomy_variant: expected 0, or k > 0 for a vessel anatomy (aortic_arch, ica_aneurysm)");
  }
  if (p.stiffness_scale <= 0.0 || p.remanence_scale < 0.0 || p.field_magnitude < 0.0 || p.field_magnitude > 1.0 ||
      p.friction < 0.0 || p.friction > 2.0 || !std::isfinite(p.stiffness_scale + p.remanence_scale + p.friction)) {
    throw std::invalid_argument(
        "episode parameters out of range: stiffness_scale > 0, remanence_scale >= 0, "
        "field_magnitude in [0, 1] T, friction in [0, 2]");
  }
  EpisodeParameters physical = p, built = parameters_;
  physical.field_magnitude = built.field_magnitude = 0.0;  // the field is the action's, not the simulation's
  if (physical == built) {
    sim_->load_state(initial_);
  } else {
    build(p);
  }
  parameters_ = p;
  frame_ = initial_frame_;
  s_ = path_.project(sim_->state().position.back()).s;
  done_ = false;
  steps_ = 0;
}

double NavigationTask::project(const Eigen::Vector3d& tip) const {
  // Only the part of the path near the last projection: the arch's ascending and descending limbs are closer to
  // each other than the tip's step.
  const std::vector<Eigen::Vector3d>& p = path_.points();
  const std::vector<double>& s = path_.arc_length();
  const double lo = s_ - 0.02, hi = s_ + 0.05;
  double best = std::numeric_limits<double>::infinity(), best_s = s_;
  for (std::size_t k = 0; k + 1 < p.size(); ++k) {
    if (s[k + 1] < lo || s[k] > hi) continue;
    const Eigen::Vector3d d = p[k + 1] - p[k];
    const double t = std::clamp((tip - p[k]).dot(d) / d.squaredNorm(), 0.0, 1.0);
    const double distance = (p[k] + t * d - tip).squaredNorm();
    if (distance < best) {
      best = distance;
      best_s = s[k] + t * (s[k + 1] - s[k]);
    }
  }
  return best_s;
}

StepOutcome NavigationTask::step(const double* action) {
  if (done_) throw std::logic_error("the episode is over: call reset() first");
  StepOutcome out;
  double a[kActionSize];
  for (int k = 0; k < kActionSize; ++k) a[k] = std::isfinite(action[k]) ? std::clamp(action[k], -1.0, 1.0) : 0.0;
  // 1. The field direction turns about the field frame's first two axes.
  const double dt = sim_->time_step();
  const Eigen::Vector3d turn(a[0] * settings_.max_turn_rate * dt, a[1] * settings_.max_turn_rate * dt, 0.0);
  if (turn.norm() > 0.0) {
    frame_ = (frame_ * Eigen::Quaterniond(Eigen::AngleAxisd(turn.norm(), turn.normalized()))).normalized();
  }
  InputSample command;
  command.field = field();
  command.insertion_speed = a[2] * settings_.max_insertion_speed;
  // 2. The simulation step; a failure ends the episode.
  ++steps_;
  try {
    sim_->step(command);
  } catch (const SimulationError& e) {
    out.error = e.what();
    out.truncated = true;
    out.reward = -settings_.failure_penalty;
    done_ = true;
    return out;
  }
  // 3. Reward: progress along the path, contact force above the threshold, the target.
  const Eigen::Vector3d tip = sim_->state().position.back();
  const double s = project(tip);
  out.progress = s - s_;
  s_ = s;
  for (const RodContact& c : sim_->contacts()) out.contact_force += c.force.norm();
  out.reward = settings_.progress_reward * out.progress -
               settings_.force_penalty * std::max(0.0, out.contact_force - settings_.force_threshold);
  out.terminated = target_.contains(tip);
  if (out.terminated) out.reward += settings_.target_bonus;
  out.truncated = !out.terminated && sim_->time() >= settings_.time_limit - 0.5 * dt;
  done_ = out.terminated || out.truncated;
  return out;
}

void NavigationTask::observe(double* out) const {
  const RodState& state = sim_->state();
  auto put = [&out](const Eigen::Vector3d& v) {
    for (int k = 0; k < 3; ++k) *out++ = v[k];
  };
  put(state.position.back());
  put(state.orientation.back() * Eigen::Vector3d::UnitX());
  // The instrument from the tip back, by arc length (the rod is nearly inextensible), not behind the entry.
  const std::vector<double>& arc = sim_->rod().arc_length;
  const double total = sim_->rod().total_length();
  const double entry = total - sim_->inserted_length();
  std::size_t i = arc.size() - 1;
  for (int j = 0; j < settings_.shape_points; ++j) {
    const double s = std::max(total - j * settings_.shape_spacing, entry);
    while (i > 0 && arc[i - 1] >= s) --i;
    // s lies in [arc[i - 1], arc[i]] (or at node 0).
    if (i == 0) {
      put(state.position.front());
      continue;
    }
    const double t = (s - arc[i - 1]) / (arc[i] - arc[i - 1]);
    put((1.0 - t) * state.position[i - 1] + t * state.position[i]);
  }
  put(field());
  put(frame_ * Eigen::Vector3d::UnitX());
  put(frame_ * Eigen::Vector3d::UnitY());
  put(frame_ * Eigen::Vector3d::UnitZ());
  put(target_.reference_point());
  *out++ = sim_->inserted_length();
}

Eigen::Vector3d NavigationTask::action_towards(const Eigen::Vector3d& direction, double speed) const {
  Eigen::Vector3d action = Eigen::Vector3d::Zero();
  action.z() = std::clamp(speed / settings_.max_insertion_speed, -1.0, 1.0);
  if (direction.norm() == 0.0) return action;
  // The rotation about an axis in the frame's xy plane that takes its z axis to the direction.
  const Eigen::Vector3d local = frame_.conjugate() * direction.normalized();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ().cross(local);
  const double angle = std::atan2(axis.norm(), local.z());
  if (axis.norm() < 1e-12)
    axis = local.z() > 0.0 ? Eigen::Vector3d(Eigen::Vector3d::Zero()) : Eigen::Vector3d(Eigen::Vector3d::UnitX());
  const Eigen::Vector3d w = axis.norm() > 0.0 ? Eigen::Vector3d(angle * axis.normalized()) : Eigen::Vector3d::Zero();
  const double per_step = settings_.max_turn_rate * sim_->time_step();
  double a0 = w.x() / per_step, a1 = w.y() / per_step;
  const double largest = std::max(std::abs(a0), std::abs(a1));
  if (largest > 1.0) {
    a0 /= largest;
    a1 /= largest;
  }
  action.x() = a0;
  action.y() = a1;
  return action;
}

}  // namespace mcrsim::python
