#pragma once
// The one parallel loop of the project: independent jobs (the designs of a sweep, the candidates of an
// identification) spread over a fixed number of threads.
#include <cstddef>
#include <functional>

namespace mcrsim {

// Runs job(0) .. job(count - 1) on at most `threads` threads (1: in order on the calling thread), each job
// taken as soon as a thread is free, so that jobs of different cost balance. Job k must write only its own
// results: they then do not depend on the scheduling. After the first job that throws no further job is
// started; once the running ones have ended, that exception is rethrown here.
void parallel_for(std::size_t count, int threads, const std::function<void(std::size_t)>& job);

}  // namespace mcrsim
