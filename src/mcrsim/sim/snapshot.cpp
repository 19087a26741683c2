#include "mcrsim/sim/snapshot.hpp"

#include <cstdint>
#include <cstring>
#include <stdexcept>

namespace mcrsim {

namespace {
constexpr std::string_view kMagic = "mcrsim-state-2\n";

class Writer {
 public:
  void raw(const void* data, std::size_t size) { out_.append(static_cast<const char*>(data), size); }
  void number(double v) { raw(&v, sizeof v); }
  void integer(std::int64_t v) { raw(&v, sizeof v); }
  void vector(const Eigen::Vector3d& v) {
    for (int k = 0; k < 3; ++k) number(v[k]);
  }
  void quaternion(const Eigen::Quaterniond& q) {
    for (double c : {q.x(), q.y(), q.z(), q.w()}) number(c);
  }
  void contacts(const std::vector<RodContact>& list) {
    integer(static_cast<std::int64_t>(list.size()));
    for (const RodContact& c : list) {
      integer(c.segment);
      number(c.parameter);
      vector(c.point);
      vector(c.normal);
      vector(c.force);
      number(c.normal_force);
      number(c.gap);
      number(c.end_gap);
    }
  }
  std::string take() { return std::move(out_); }

 private:
  std::string out_;
};

class Reader {
 public:
  explicit Reader(std::string_view in) : in_(in) {}
  void raw(void* data, std::size_t size) {
    if (in_.size() - at_ < size) throw std::invalid_argument("the state is truncated");
    std::memcpy(data, in_.data() + at_, size);
    at_ += size;
  }
  double number() {
    double v = 0.0;
    raw(&v, sizeof v);
    return v;
  }
  std::int64_t integer() {
    std::int64_t v = 0;
    raw(&v, sizeof v);
    return v;
  }
  std::size_t count() {
    const std::int64_t n = integer();
    // Every counted item takes at least 8 bytes: a larger count is corrupt data, not an allocation to try.
    if (n < 0 || static_cast<std::size_t>(n) > (in_.size() - at_) / 8)
      throw std::invalid_argument("the state is corrupt");
    return static_cast<std::size_t>(n);
  }
  Eigen::Vector3d vector() {
    Eigen::Vector3d v;
    for (int k = 0; k < 3; ++k) v[k] = number();
    return v;
  }
  Eigen::Quaterniond quaternion() {
    const double x = number(), y = number(), z = number(), w = number();
    return Eigen::Quaterniond(w, x, y, z);
  }
  std::vector<RodContact> contacts() {
    std::vector<RodContact> list(count());
    for (RodContact& c : list) {
      c.segment = static_cast<int>(integer());
      c.parameter = number();
      c.point = vector();
      c.normal = vector();
      c.force = vector();
      c.normal_force = number();
      c.gap = number();
      c.end_gap = number();
    }
    return list;
  }
  bool done() const { return at_ == in_.size(); }

 private:
  std::string_view in_;
  std::size_t at_ = 0;
};
}  // namespace

std::string to_bytes(const SimulationSnapshot& s) {
  Writer w;
  w.raw(kMagic.data(), kMagic.size());
  w.integer(static_cast<std::int64_t>(s.state.position.size()));
  for (std::size_t i = 0; i < s.state.position.size(); ++i) {
    w.vector(s.state.position[i]);
    w.quaternion(s.state.orientation[i]);
    w.vector(s.state.velocity[i]);
    w.vector(s.state.angular_velocity[i]);
  }
  w.number(s.time);
  w.number(s.inserted);
  w.number(s.advancer_force);
  w.integer(s.advancer_stalled ? 1 : 0);
  w.vector(s.command.field);
  w.number(s.command.insertion_speed);
  w.integer(s.command.insertion ? 1 : 0);
  w.number(s.command.insertion.value_or(0.0));
  w.integer(s.command.gradient ? 1 : 0);
  for (Eigen::Index k = 0; k < 5; ++k) w.number(s.command.gradient ? (*s.command.gradient)[k] : 0.0);
  w.integer(s.command.force ? 1 : 0);
  w.vector(s.command.force.value_or(Eigen::Vector3d::Zero()));
  w.vector(s.command_point);
  w.vector(s.command_moment);
  w.contacts(s.contacts);
  w.contacts(s.remembered);
  w.integer(s.first_trial_accepted ? 1 : 0);
  w.integer(s.split);
  w.integer(s.calm);
  const SimulationTotals& t = s.totals;
  for (long v : {t.steps, t.newton_iterations, t.substeps, t.contacts, t.advancer_stalls, t.saturated_steps,
                 t.commands_outside_workspace, t.steps_outside_workspace}) {
    w.integer(v);
  }
  for (double v :
       {t.max_contact_force, t.max_total_contact_force, t.contact_force_sum, t.max_advancer_force, t.first_stall,
        t.tip_path_length, t.max_current, t.max_saturation_error, t.saturation_error_sum, t.first_outside_time}) {
    w.number(v);
  }
  w.vector(t.first_outside_position);
  w.number(s.first_reached);
  w.vector(s.previous_tip);
  return w.take();
}

SimulationSnapshot snapshot_from_bytes(std::string_view bytes) {
  if (bytes.substr(0, kMagic.size()) != kMagic) throw std::invalid_argument("not an mcrsim state (wrong header)");
  Reader r(bytes.substr(kMagic.size()));
  SimulationSnapshot s;
  const std::size_t n = r.count();
  s.state.position.resize(n);
  s.state.orientation.resize(n);
  s.state.velocity.resize(n);
  s.state.angular_velocity.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    s.state.position[i] = r.vector();
    s.state.orientation[i] = r.quaternion();
    s.state.velocity[i] = r.vector();
    s.state.angular_velocity[i] = r.vector();
  }
  s.time = r.number();
  s.inserted = r.number();
  s.advancer_force = r.number();
  s.advancer_stalled = r.integer() != 0;
  s.command.field = r.vector();
  s.command.insertion_speed = r.number();
  const bool has_insertion = r.integer() != 0;
  const double insertion = r.number();
  if (has_insertion) s.command.insertion = insertion;
  const bool has_gradient = r.integer() != 0;
  PackedGradient gradient;
  for (Eigen::Index k = 0; k < 5; ++k) gradient[k] = r.number();
  if (has_gradient) s.command.gradient = gradient;
  const bool has_force = r.integer() != 0;
  const Eigen::Vector3d force = r.vector();
  if (has_force) s.command.force = force;
  s.command_point = r.vector();
  s.command_moment = r.vector();
  s.contacts = r.contacts();
  s.remembered = r.contacts();
  s.first_trial_accepted = r.integer() != 0;
  s.split = static_cast<int>(r.integer());
  s.calm = static_cast<int>(r.integer());
  SimulationTotals& t = s.totals;
  for (long* v : {&t.steps, &t.newton_iterations, &t.substeps, &t.contacts, &t.advancer_stalls, &t.saturated_steps,
                  &t.commands_outside_workspace, &t.steps_outside_workspace}) {
    *v = static_cast<long>(r.integer());
  }
  for (double* v :
       {&t.max_contact_force, &t.max_total_contact_force, &t.contact_force_sum, &t.max_advancer_force, &t.first_stall,
        &t.tip_path_length, &t.max_current, &t.max_saturation_error, &t.saturation_error_sum, &t.first_outside_time}) {
    *v = r.number();
  }
  t.first_outside_position = r.vector();
  s.first_reached = r.number();
  s.previous_tip = r.vector();
  if (!r.done()) throw std::invalid_argument("the state has trailing data");
  return s;
}

}  // namespace mcrsim
