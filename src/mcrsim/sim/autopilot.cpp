#include "mcrsim/sim/autopilot.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "mcrsim/sim/simulation.hpp"

namespace mcrsim {

namespace {

using anatomy::Centerline;
using Eigen::Vector3d;

// `c` from arc length `from` to `to`: the samples strictly between, then the point at `to` (the point at
// `from` too when `points` is empty).
void append_range(const Centerline& c, double from, double to, std::vector<Vector3d>& points,
                  std::vector<double>& radii) {
  auto add = [&](const Vector3d& p, double r) {
    if (!points.empty() && (p - points.back()).norm() < 1e-9) return;
    points.push_back(p);
    radii.push_back(r);
  };
  if (points.empty()) add(c.position(from), c.radius(from));
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (c.arc_length()[i] > from && c.arc_length()[i] < to) add(c.points()[i], c.radii()[i]);
  }
  add(c.position(to), c.radius(to));
}

// The centerline (other than `c`) on which `c` starts, or -1 for the main one.
int parent_of(const anatomy::Anatomy& a, std::size_t c) {
  if (c == 0) return -1;
  int best = -1;
  double best_distance = 1e-4;  // a branch starts on its parent's centerline
  for (std::size_t p = 0; p < a.centerlines.size(); ++p) {
    if (p == c) continue;
    // A sibling that starts where `c` starts is not its parent.
    const anatomy::CenterlineProjection on = a.centerlines[p].project(a.centerlines[c].points().front());
    if (on.distance < best_distance && on.s > 1e-6) {
      best_distance = on.distance;
      best = static_cast<int>(p);
    }
  }
  return best;
}

// The chain of centerlines from the main one to `c`.
std::vector<std::size_t> chain_to(const anatomy::Anatomy& a, std::size_t c) {
  std::vector<std::size_t> chain{c};
  for (int guard = 0; guard < 16; ++guard) {
    const int p = parent_of(a, chain.back());
    if (p < 0) break;
    chain.push_back(static_cast<std::size_t>(p));
  }
  std::reverse(chain.begin(), chain.end());
  if (chain.front() != 0)
    throw std::invalid_argument("centerline '" + a.centerlines[c].name() + "' is not joined to the main one");
  return chain;
}

}  // namespace

Centerline target_path(const anatomy::Anatomy& a, const std::string& target_name) {
  const anatomy::Target& target = a.target(target_name);  // throws std::out_of_range
  std::vector<Vector3d> points;
  std::vector<double> radii;
  const Centerline& main = a.centerlines.front();
  const double s_entry = main.project(a.entry.position).s;
  std::size_t branch = a.centerlines.size();
  for (std::size_t c = 1; c < a.centerlines.size(); ++c) {
    if (a.centerlines[c].name() == target_name) branch = c;
  }
  if (branch < a.centerlines.size()) {
    // Along each parent up to where the next centerline of the chain starts, then the branch.
    const std::vector<std::size_t> chain = chain_to(a, branch);
    for (std::size_t k = 0; k + 1 < chain.size(); ++k) {
      const Centerline& parent = a.centerlines[chain[k]];
      const double s_join = parent.project(a.centerlines[chain[k + 1]].points().front()).s;
      append_range(parent, k == 0 ? s_entry : 0.0, s_join, points, radii);
    }
    const Centerline& last = a.centerlines[branch];
    append_range(last, 0.0, last.length(), points, radii);
  } else {
    // A ball: along the main centerline to its point closest to the ball, then straight to the centre.
    const Vector3d goal = target.reference_point();
    append_range(main, s_entry, std::max(main.project(goal).s, s_entry + 1e-3), points, radii);
    const Vector3d from = points.back();
    const double r = radii.back();
    const int pieces = static_cast<int>(std::ceil((goal - from).norm() / 5e-4));
    for (int k = 1; k <= pieces; ++k) {
      points.push_back(from + (goal - from) * (static_cast<double>(k) / pieces));
      radii.push_back(r);
    }
  }
  return Centerline("path to " + target_name, std::move(points), std::move(radii));
}

Autopilot::Autopilot(const anatomy::Anatomy& anatomy, const std::string& target, AutopilotSettings settings)
    : path_(target_path(anatomy, target)), settings_(settings), s_target_(path_.length()) {
  const anatomy::Target& region = anatomy.target(target);
  for (const Centerline& c : anatomy.centerlines) ball_target_ = ball_target_ && c.name() != target;
  for (std::size_t i = 0; i < path_.size(); ++i) {
    if (region.contains(path_.points()[i])) {
      s_target_ = path_.arc_length()[i];
      break;
    }
  }
}

InputSample Autopilot::command(const Simulation& sim) {
  const RodState& state = sim.state();
  const Vector3d tip = state.position.back();
  const Vector3d heading = state.orientation.back() * Vector3d::UnitX();

  // Progress along the path: the closest sample within a window around the last one, so that a path that
  // folds back on itself (the arch, the siphon) is followed in order.
  const auto& s = path_.arc_length();
  double best = std::numeric_limits<double>::infinity();
  double s_best = s_;
  for (std::size_t i = 0; i < path_.size(); ++i) {
    if (s[i] < s_ - 0.01 || s[i] > s_ + 0.03) continue;
    const double d = (path_.points()[i] - tip).squaredNorm();
    if (d < best) {
      best = d;
      s_best = s[i];
    }
  }
  s_ = s_best;

  // Aim at the path a look-ahead further on, and back towards the centerline: a tip that rides the outer
  // wall would otherwise poke into every ostium on it.
  // Far from the target a long look-ahead keeps the loop calm; near it, a short one turns the tip in.
  const bool near = s_ > s_target_ - settings_.approach;
  const Vector3d ahead = path_.position(s_ + (near ? settings_.lookahead : settings_.far_lookahead));
  // The pull starts half a radius off the centerline, so that a tip near the middle is not chased around.
  const Vector3d to_centre = path_.position(s_) - tip;
  const double off_centre = to_centre.norm() / std::max(path_.radius(s_), 1e-4);
  Vector3d want = (ahead - tip).normalized();
  if (off_centre > 0.5) want += settings_.centering * (off_centre - 0.5) / 0.5 * to_centre.normalized();
  if (settings_.planar) want.z() = 0.0;
  want = want.norm() > 1e-9 ? want.normalized() : path_.tangent(s_);
  Vector3d dir = heading;
  if (settings_.planar) dir.z() = 0.0;
  dir = dir.norm() > 1e-9 ? dir.normalized() : want;
  // Lead: rotate the field beyond `want`, away from the tip's heading, by lead x the angle between them.
  const double error = std::acos(std::clamp(dir.dot(want), -1.0, 1.0));
  Vector3d field_dir = want;
  const Vector3d axis = dir.cross(want);
  if (error > 1e-6 && axis.norm() > 1e-9) {
    const double extra = std::min(settings_.lead * error, settings_.max_lead_angle);
    field_dir = Eigen::AngleAxisd(extra, axis.normalized()) * want;
  }

  // The field follows the aim through a first-order lag, as an operator's hand would: a command that jumped
  // with every wobble of the tip would make the loop chatter.
  InputSample out;
  const Vector3d aim = settings_.field * field_dir;
  const double dt = sim.time_step();
  field_ = started_ ? (field_ + std::min(1.0, dt / std::max(settings_.smoothing, 1e-9)) * (aim - field_)).eval() : aim;
  started_ = true;
  out.field = field_;
  // Advance at full speed while the tip heads along the path, slower as it turns away; pull back while the
  // tip is off the path (in a wrong branch); stop a little past the target.
  out.insertion_speed = settings_.insertion_speed * std::clamp(std::cos(error), 0.25, 1.0);
  const double off = std::sqrt(best) - path_.radius(s_);
  if (off > settings_.off_path_margin) out.insertion_speed = -settings_.insertion_speed;
  // Into a branch the tip goes a little further; a ball (an aneurysm, a goal) is entered and held.
  if (sim.has_target() && sim.tip_in_target() && stop_at_ < 0.0) {
    stop_at_ = sim.inserted_length() + (ball_target_ ? 0.0 : settings_.overshoot);
  }
  if (stop_at_ >= 0.0 && sim.inserted_length() >= stop_at_) out.insertion_speed = 0.0;
  // A jammed instrument (the advancer force near its limit) is not pushed on: ease off until it relaxes.
  if (const auto& limit = sim.scene().instrument.max_advancer_force; limit && sim.has_advancer()) {
    if (sim.advancer_stalled() || sim.advancer_force() > settings_.ease_at * *limit) easing_ = true;
    if (sim.advancer_force() < settings_.resume_at * *limit) easing_ = false;
    if (easing_ && out.insertion_speed > 0.0) out.insertion_speed = -settings_.ease_speed * settings_.insertion_speed;
  }
  return out;
}

}  // namespace mcrsim
