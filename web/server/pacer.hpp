#pragma once
// Paces simulated time to the wall clock at a speed factor (simulated seconds per wall second; 0: as fast as
// the machine gives) and measures the real-time factor achieved. Times are seconds; the caller passes the
// wall clock, so the logic is testable without waiting.
#include <deque>
#include <utility>

namespace mcrsim::web {

class Pacer {
 public:
  // `max_lag`: wall seconds the simulation may fall behind before the debt is forgiven (a machine that cannot
  // keep up runs as fast as it can, it does not race later to catch up).
  explicit Pacer(double factor = 1.0, double max_lag = 0.25) : factor_(factor), max_lag_(max_lag) {}

  double factor() const { return factor_; }
  // Starts pacing from (wall, sim): after a pause, a reset or a new factor.
  void anchor(double wall, double sim) {
    wall0_ = wall;
    sim0_ = sim;
  }
  void set_factor(double factor, double wall, double sim) {
    factor_ = factor;
    anchor(wall, sim);
  }
  // Whether the step from `sim` to `sim + dt` is due at `wall`.
  bool due(double wall, double sim, double dt) {
    if (factor_ == 0.0) return true;
    const double lag = (sim0_ + factor_ * (wall - wall0_) - (sim + dt)) / factor_;  // wall seconds behind
    if (lag > max_lag_) anchor(wall - max_lag_, sim + dt);
    return lag >= 0.0;
  }
  // Wall time at which the step from `sim` to `sim + dt` falls due (now for as fast as possible).
  double due_at(double sim, double dt) const { return factor_ == 0.0 ? wall0_ : wall0_ + (sim + dt - sim0_) / factor_; }

  // Real-time factor over the last `window` wall seconds, from samples (wall, sim) given by the caller.
  void sample(double wall, double sim, double window = 1.0) {
    samples_.emplace_back(wall, sim);
    while (samples_.size() > 2 && samples_.front().first < wall - window) samples_.pop_front();
  }
  void clear_samples() { samples_.clear(); }
  double achieved() const {
    if (samples_.size() < 2) return 0.0;
    const double dw = samples_.back().first - samples_.front().first;
    return dw > 0.0 ? (samples_.back().second - samples_.front().second) / dw : 0.0;
  }

 private:
  double factor_, max_lag_;
  double wall0_ = 0.0, sim0_ = 0.0;
  std::deque<std::pair<double, double>> samples_;
};

}  // namespace mcrsim::web
