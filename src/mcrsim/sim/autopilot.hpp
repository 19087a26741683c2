#pragma once
// A path-following operator: steers the tip along an anatomy's centerline to a named target, as a
// physician would with a joystick. Each step it looks a little ahead along the path from the tip, points the
// desired field there (leading the tip by its direction error, since a soft tip lags the field) and
// advances while the tip heads along the path. Recorded, its commands are an inputs file that replays the
// navigation open loop (the shipped scenarios' inputs were made this way).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "mcrsim/anatomy/anatomy.hpp"
#include "mcrsim/sim/inputs.hpp"

namespace mcrsim {

class Simulation;

struct AutopilotSettings {
  double field = 0.02;             // T, magnitude of the desired field
  double insertion_speed = 0.02;   // m/s while the tip heads along the path
  double lookahead = 0.02;         // m along the path ahead of the tip, near the target
  double far_lookahead = 0.05;     // m, further from the target
  double approach = 0.06;          // m along the path before the target where the short look-ahead starts
  double centering = 1.0;          // weight of the pull back to the centerline (1: 45 deg at the wall)
  double lead = 0.0;               // the field leads the look-ahead direction by lead x (direction error)
  double max_lead_angle = 1.0;     // rad, largest angle between the field and the look-ahead direction
  double off_path_margin = 0.003;  // m beyond the lumen radius: the tip is in a wrong branch, pull back
  double overshoot = 0.015;        // m: inserted this far into a branch target after reaching it, then stop
  double smoothing = 0.25;         // s, time constant of the field command's lag
  bool planar = false;             // keep the field in the plane z = 0 (planar phantoms)
  // A careful operator does not keep pushing a jammed instrument: with a force-limited advancer
  // (instrument.advancer.max_force), once the advancer force passes `ease_at` of the limit or the advancer
  // stalls, the operator eases off (retracts at `ease_speed` of the insertion speed) until the force is back
  // below `resume_at` of the limit.
  double ease_at = 0.8;
  double resume_at = 0.4;
  double ease_speed = 0.25;
};

// The polyline the autopilot follows: from the anatomy's entry along its centerlines to the target.
// A branch target follows its parent centerlines to the branch's root and then the branch; a ball target
// follows the main centerline to its point closest to the ball and then goes straight to the ball's centre.
anatomy::Centerline target_path(const anatomy::Anatomy& anatomy, const std::string& target);

class Autopilot {
 public:
  // Follows target_path(anatomy, target); throws std::out_of_range for an unknown target.
  Autopilot(const anatomy::Anatomy& anatomy, const std::string& target, AutopilotSettings settings);

  // The command for the step that ends at `sim.time() + dt`, from the simulation's current state.
  InputSample command(const Simulation& sim);

  const anatomy::Centerline& path() const { return path_; }
  double progress() const { return s_; }  // arc length of the tip's projection on the path, m

 private:
  anatomy::Centerline path_;
  AutopilotSettings settings_;
  double s_ = 0.0;
  double s_target_ = 0.0;    // arc length where the path enters the target region
  bool ball_target_ = true;  // the target is a ball (no centerline of its name)
  double stop_at_ = -1.0;
  Eigen::Vector3d field_ = Eigen::Vector3d::Zero();
  bool started_ = false;  // inserted length at which to stop (after reaching the target)
  bool easing_ = false;   // easing off a jammed instrument (see AutopilotSettings::ease_at)
};

}  // namespace mcrsim
