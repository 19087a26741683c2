#pragma once
// A team of threads kept for repeated parallel loops (a batch of environments stepped together at every step):
// parallel_for's loop on a oneTBB arena made once instead of at every call.
#include <cstddef>
#include <functional>
#include <memory>

namespace mcrsim {

class ThreadTeam {
 public:
  explicit ThreadTeam(int threads);  // at least 1; the calling thread is one of them
  ~ThreadTeam();
  ThreadTeam(const ThreadTeam&) = delete;
  ThreadTeam& operator=(const ThreadTeam&) = delete;

  int threads() const { return threads_; }
  // As parallel_for(count, threads(), job): every job once, one at a time to each free thread; after the first
  // job that throws no further job starts, and its exception is rethrown here once the running ones have ended.
  void run(std::size_t count, const std::function<void(std::size_t)>& job);

 private:
  struct Arena;
  std::unique_ptr<Arena> arena_;
  int threads_;
};

}  // namespace mcrsim
