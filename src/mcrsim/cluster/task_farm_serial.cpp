// A build without MPI: one process; a farm is a parallel_for over its threads.
#include <cstdio>
#include <mutex>

#include "mcrsim/cluster/task_farm.hpp"
#include "mcrsim/core/parallel_for.hpp"

namespace mcrsim::cluster {

bool built_with_mpi() { return false; }

Session::Session() {
  if (launched_by_mpi()) {
    std::fprintf(stderr,
                 "mcrsim: started by an MPI launcher, but this build has no MPI (configure with MCRSIM_WITH_MPI=ON "
                 "and libopenmpi-dev installed); every process runs the whole command alone\n");
  }
}
Session::~Session() = default;

std::vector<int> Session::all_status(int status) const { return {status}; }

struct TaskFarm::Impl {
  Work work;
  int threads = 1;
};

TaskFarm::TaskFarm(const Session&, Work work, int threads) : impl_(std::make_unique<Impl>()) {
  impl_->work = std::move(work);
  impl_->threads = threads;
}
TaskFarm::~TaskFarm() = default;

void TaskFarm::run(const std::vector<Bytes>& inputs, const Done& done) {
  std::mutex mutex;
  parallel_for(inputs.size(), impl_->threads, [&](std::size_t k) {
    Bytes result = impl_->work(inputs[k]);
    const std::lock_guard<std::mutex> lock(mutex);
    done(k, std::move(result));
  });
}

void serve(const Session&, const Work&, int) {}

}  // namespace mcrsim::cluster
