#pragma once
// n navigation tasks stepped together by a small pool of threads. Each task is independent and deterministic,
// so a batch gives the same numbers as the tasks stepped one after another, whatever thread runs which task.
#include <condition_variable>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "navigation.hpp"

namespace mcrsim::python {

// Runs job(i) for i in [0, n) on `threads` workers (the caller's thread is one of them) and waits.
class ThreadPool {
 public:
  explicit ThreadPool(int threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  // The first exception a job threw is rethrown here, after every job has ended.
  void run(int n, const std::function<void(int)>& job);
  int threads() const { return static_cast<int>(workers_.size()) + 1; }

 private:
  void work();
  void drain(std::unique_lock<std::mutex>& lock);

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_, finished_;
  const std::function<void(int)>* job_ = nullptr;
  int n_ = 0, next_ = 0, running_ = 0;
  long generation_ = 0;
  bool stop_ = false;
  std::exception_ptr error_;
};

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
  int threads() const { return pool_.threads(); }

  // Resets every task (task i with seed seeds[i] when given, and parameters[i] or `randomization` for this
  // episode when given, as NavigationTask::reset); returns the n observations.
  std::vector<double> reset(const std::vector<std::optional<std::uint64_t>>& seeds,
                            const std::vector<std::optional<EpisodeParameters>>& parameters = {},
                            const std::optional<Randomization>& randomization = std::nullopt);
  // Steps every task with its row of `actions` (n x 3); a task whose episode ended is reset at once.
  BatchStep step(const double* actions);

 private:
  std::vector<std::unique_ptr<NavigationTask>> tasks_;
  ThreadPool pool_;
};

}  // namespace mcrsim::python
