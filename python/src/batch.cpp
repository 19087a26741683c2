#include "batch.hpp"

#include <algorithm>

namespace mcrsim::python {

NavigationBatch::NavigationBatch(std::vector<std::unique_ptr<NavigationTask>> tasks, int threads)
    : tasks_(std::move(tasks)), team_(std::max(1, std::min(threads, static_cast<int>(tasks_.size())))) {}

std::vector<double> NavigationBatch::reset(const std::vector<std::optional<std::uint64_t>>& seeds,
                                           const std::vector<std::optional<EpisodeParameters>>& parameters,
                                           const std::optional<Randomization>& randomization) {
  const auto size = static_cast<std::size_t>(tasks_.front()->observation_size());
  std::vector<double> observations(tasks_.size() * size);
  team_.run(tasks_.size(), [&](std::size_t u) {
    tasks_[u]->reset(u < seeds.size() ? seeds[u] : std::nullopt, u < parameters.size() ? parameters[u] : std::nullopt,
                     randomization);
    tasks_[u]->observe(observations.data() + u * size);
  });
  return observations;
}

BatchStep NavigationBatch::step(const double* actions) {
  const auto size = static_cast<std::size_t>(tasks_.front()->observation_size());
  BatchStep out;
  out.observations.resize(tasks_.size() * size);
  out.final_observations.assign(tasks_.size() * size, 0.0);
  out.outcomes.resize(tasks_.size());
  team_.run(tasks_.size(), [&](std::size_t u) {
    NavigationTask& task = *tasks_[u];
    out.outcomes[u] = task.step(actions + u * NavigationTask::kActionSize);
    if (task.done()) {
      task.observe(out.final_observations.data() + u * size);
      task.reset(std::nullopt);
    }
    task.observe(out.observations.data() + u * size);
  });
  return out;
}

}  // namespace mcrsim::python
