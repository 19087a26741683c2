#include "mcrsim/core/parallel_for.hpp"

#include "mcrsim/core/thread_team.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>

namespace mcrsim {

// oneTBB rather than threads of our own: an arena of `threads` slots bounds the concurrency as --jobs asks,
// a simple partitioner with grain 1 hands out one job at a time, and the first exception cancels the jobs
// not yet started and is rethrown in the caller.
namespace {
void run_in(tbb::task_arena& arena, std::size_t count, const std::function<void(std::size_t)>& job) {
  arena.execute([&] {
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, count, 1),
        [&](const tbb::blocked_range<std::size_t>& range) {
          for (std::size_t k = range.begin(); k != range.end(); ++k) job(k);
        },
        tbb::simple_partitioner());
  });
}
}  // namespace

void parallel_for(std::size_t count, int threads, const std::function<void(std::size_t)>& job) {
  const std::size_t workers = std::min<std::size_t>(count, static_cast<std::size_t>(std::max(threads, 1)));
  if (workers <= 1) {
    for (std::size_t k = 0; k < count; ++k) job(k);
    return;
  }
  ThreadTeam(static_cast<int>(workers)).run(count, job);
}

struct ThreadTeam::Arena {
  tbb::task_arena arena;
};

ThreadTeam::ThreadTeam(int threads) : threads_(std::max(threads, 1)) {
  if (threads_ > 1) arena_ = std::make_unique<Arena>(Arena{tbb::task_arena(threads_)});
}

ThreadTeam::~ThreadTeam() = default;

void ThreadTeam::run(std::size_t count, const std::function<void(std::size_t)>& job) {
  if (!arena_ || count <= 1) {
    for (std::size_t k = 0; k < count; ++k) job(k);
    return;
  }
  run_in(arena_->arena, count, job);
}

}  // namespace mcrsim
