#include "batch.hpp"

#include <algorithm>

namespace mcrsim::python {

ThreadPool::ThreadPool(int threads) {
  for (int k = 1; k < threads; ++k) workers_.emplace_back([this] { work(); });
}

ThreadPool::~ThreadPool() {
  {
    const std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  for (std::thread& t : workers_) t.join();
}

void ThreadPool::drain(std::unique_lock<std::mutex>& lock) {
  // Takes jobs until none is left (the lock is held between jobs).
  while (next_ < n_) {
    const int i = next_++;
    ++running_;
    lock.unlock();
    std::exception_ptr error;
    try {
      (*job_)(i);
    } catch (...) {
      error = std::current_exception();
    }
    lock.lock();
    if (error && !error_) error_ = error;
    if (--running_ == 0 && next_ >= n_) finished_.notify_all();
  }
}

void ThreadPool::work() {
  long seen = 0;
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
    if (stop_) return;
    seen = generation_;
    drain(lock);
  }
}

void ThreadPool::run(int n, const std::function<void(int)>& job) {
  std::unique_lock<std::mutex> lock(mutex_);
  job_ = &job;
  n_ = n;
  next_ = 0;
  error_ = nullptr;
  ++generation_;
  wake_.notify_all();
  drain(lock);
  finished_.wait(lock, [&] { return next_ >= n_ && running_ == 0; });
  job_ = nullptr;
  const std::exception_ptr error = error_;
  error_ = nullptr;
  if (error) std::rethrow_exception(error);
}

NavigationBatch::NavigationBatch(std::vector<std::unique_ptr<NavigationTask>> tasks, int threads)
    : tasks_(std::move(tasks)), pool_(std::max(1, std::min(threads, static_cast<int>(tasks_.size())))) {}

std::vector<double> NavigationBatch::reset(const std::vector<std::optional<std::uint64_t>>& seeds,
                                           const std::vector<std::optional<EpisodeParameters>>& parameters,
                                           const std::optional<Randomization>& randomization) {
  const auto size = static_cast<std::size_t>(tasks_.front()->observation_size());
  std::vector<double> observations(tasks_.size() * size);
  pool_.run(this->size(), [&](int i) {
    const auto u = static_cast<std::size_t>(i);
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
  pool_.run(this->size(), [&](int i) {
    const auto u = static_cast<std::size_t>(i);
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
