#pragma once
// n navigation tasks stepped together by a team of threads (core/thread_team.hpp, the project's parallel loop). Each
// task is independent and deterministic, so a batch gives the same numbers as the tasks stepped one after another,
// whatever thread runs which task.
#include <memory>
#include <vector>

#include "mcrsim/core/thread_team.hpp"
#include "navigation.hpp"

namespace mcrsim::python {

struct BatchStep {
  std::vector<double> observations;        // n x observation_size, after the auto-reset
  std::vector<double> final_observations;  // n x observation_size: the last observation of an ended episode
  std::vector<StepOutcome> outcomes;
};

class NavigationBatch {
 public:
  NavigationBatch(std::vector<std::unique_ptr<NavigationTask>> tasks, int threads);

  int size() const { return static_cast<int>(tasks_.size()); }
  NavigationTask& task(int i) { return *tasks_[static_cast<std::size_t>(i)]; }
  int threads() const { return team_.threads(); }

  // Resets every task (task i with seed seeds[i] when given, and parameters[i] or `randomization` for this
  // episode when given, as NavigationTask::reset); returns the n observations.
  std::vector<double> reset(const std::vector<std::optional<std::uint64_t>>& seeds,
                            const std::vector<std::optional<EpisodeParameters>>& parameters = {},
                            const std::optional<Randomization>& randomization = std::nullopt);
  // Steps every task with its row of `actions` (n x 3); a task whose episode ended is reset at once.
  BatchStep step(const double* actions);

 private:
  std::vector<std::unique_ptr<NavigationTask>> tasks_;
  ThreadTeam team_;
};

}  // namespace mcrsim::python
