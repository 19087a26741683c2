// The farm over MPI. Messages (all MPI_BYTE on MPI_COMM_WORLD):
//   request  rank r -> 0: r's thread count, then the results of r's last batch (none at first);
//   tasks    0 -> r: a batch of at most that many (task, input) pairs;
//   stop     0 -> r: no more tasks, ever (sent by ~TaskFarm);
//   error    r -> 0: a task threw; rank 0 prints it and aborts the job with its exit status.
// Only one thread per process calls MPI at a time (MPI_THREAD_SERIALIZED): on rank 0 the communication
// thread during run(), else the main thread. Waiting for a message polls with short sleeps, so that an idle
// rank does not spin a core that its neighbours compute on.
#include <mpi.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <thread>
#include <utility>

#include "mcrsim/cluster/task_farm.hpp"
#include "mcrsim/core/error.hpp"
#include "mcrsim/core/parallel_for.hpp"

namespace mcrsim::cluster {

bool built_with_mpi() { return true; }

namespace {

enum Tag : int { kRequest = 1, kTasks = 2, kStop = 3, kError = 4 };

struct Failure {
  int code = 1;
  std::string message;
};

Failure failure_of(const std::exception_ptr& error) {
  try {
    std::rethrow_exception(error);
  } catch (const InputError& e) {
    return {2, std::string("error: ") + e.what()};
  } catch (const SimulationError& e) {
    return {3, std::string("simulation failed: ") + e.what()};
  } catch (const std::exception& e) {
    return {1, std::string("error: ") + e.what()};
  } catch (...) {
    return {1, "error: unknown exception"};
  }
}

[[noreturn]] void abort_job(int rank, const Failure& failure) {
  std::fprintf(stderr, "mcrsim: rank %d: %s\nmcrsim: ending the MPI job (exit status %d)\n", rank,
               failure.message.c_str(), failure.code);
  std::fflush(stderr);
  MPI_Abort(MPI_COMM_WORLD, failure.code);
  std::abort();
}

void send(const Bytes& bytes, int destination, int tag) {
  if (bytes.size() > static_cast<std::size_t>(INT_MAX)) {
    throw std::length_error("an MPI message of " + std::to_string(bytes.size()) + " bytes (the limit is 2 GiB)");
  }
  MPI_Send(bytes.data(), static_cast<int>(bytes.size()), MPI_BYTE, destination, tag, MPI_COMM_WORLD);
}

struct Message {
  int source = 0;
  int tag = 0;
  Bytes bytes;
};

Message receive(const MPI_Status& status) {
  int count = 0;
  MPI_Get_count(&status, MPI_BYTE, &count);
  Message m{status.MPI_SOURCE, status.MPI_TAG, Bytes(static_cast<std::size_t>(count), '\0')};
  MPI_Recv(m.bytes.data(), count, MPI_BYTE, status.MPI_SOURCE, status.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  return m;
}

std::optional<Message> try_receive(int source) {
  int flag = 0;
  MPI_Status status;
  MPI_Iprobe(source, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &status);
  if (flag == 0) return std::nullopt;
  return receive(status);
}

// Sleeps between probes: 20 us at first, growing to 1 ms while nothing arrives.
class Backoff {
 public:
  void reset() { pause_ = std::chrono::microseconds(20); }
  void wait() {
    std::this_thread::sleep_for(pause_);
    pause_ = std::min(pause_ * 2, std::chrono::microseconds(1000));
  }

 private:
  std::chrono::microseconds pause_{20};
};

Message wait_receive(int source) {
  Backoff backoff;
  for (;;) {
    if (std::optional<Message> m = try_receive(source)) return std::move(*m);
    backoff.wait();
  }
}

}  // namespace

// ---------------------------------------------------------------------------------------------------------
// Session

Session::Session() {
  if (!launched_by_mpi()) return;
  int provided = 0;
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_SERIALIZED, &provided);
  initialised_ = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  if (provided < MPI_THREAD_SERIALIZED && size_ > 1) {
    abort_job(rank_, {1, "error: the MPI library does not support MPI_THREAD_SERIALIZED, which mcrsim needs"});
  }
}

Session::~Session() {
  if (initialised_) MPI_Finalize();
}

std::vector<int> Session::all_status(int status) const {
  if (!initialised_) return {status};
  std::vector<int> all(static_cast<std::size_t>(size_));
  MPI_Allgather(&status, 1, MPI_INT, all.data(), 1, MPI_INT, MPI_COMM_WORLD);
  return all;
}

// ---------------------------------------------------------------------------------------------------------
// Rank 0

struct TaskFarm::Impl {
  const Session& session;
  Work work;
  int threads = 1;
  std::vector<std::pair<int, int>> idle;  // (rank, threads) of ranks that asked while no task was left

  Impl(const Session& s, Work w, int t) : session(s), work(std::move(w)), threads(std::max(t, 1)) {}
  void run(const std::vector<Bytes>& inputs, const Done& done);
  void finish();
};

TaskFarm::TaskFarm(const Session& session, Work work, int threads)
    : impl_(std::make_unique<Impl>(session, std::move(work), threads)) {}

TaskFarm::~TaskFarm() { impl_->finish(); }

void TaskFarm::run(const std::vector<Bytes>& inputs, const Done& done) { impl_->run(inputs, done); }

void TaskFarm::Impl::run(const std::vector<Bytes>& inputs, const Done& done) {
  const std::size_t count = inputs.size();
  std::mutex mutex;  // guards next, finished, failure and the calls of `done`
  std::size_t next = 0;
  std::size_t finished = 0;
  std::optional<Failure> failure;

  const auto take = [&]() -> std::optional<std::size_t> {
    const std::lock_guard<std::mutex> lock(mutex);
    if (failure || next >= count) return std::nullopt;
    return next++;
  };
  // Passes a result on; an exception (e.g. an unwritable output folder) ends the job.
  const auto deliver = [&](std::size_t k, Bytes result) {
    const std::lock_guard<std::mutex> lock(mutex);
    try {
      done(k, std::move(result));
    } catch (...) {
      if (!failure) failure = failure_of(std::current_exception());
    }
    ++finished;
  };

  if (!session.distributed()) {
    parallel_for(count, threads, [&](std::size_t k) {
      Bytes result = work(inputs[k]);
      const std::lock_guard<std::mutex> lock(mutex);
      done(k, std::move(result));
    });
    return;
  }

  // 1. The communication thread answers the other ranks until every result is in.
  std::thread communication([&] {
    try {
      const auto assign = [&](int rank, int capacity) {
        Writer batch;
        std::vector<std::size_t> tasks;
        while (static_cast<int>(tasks.size()) < capacity) {
          const std::optional<std::size_t> k = take();
          if (!k) break;
          tasks.push_back(*k);
        }
        if (tasks.empty()) return false;
        batch.put<std::uint64_t>(tasks.size());
        for (const std::size_t k : tasks) batch.put<std::uint64_t>(k).put_string(inputs[k]);
        send(batch.take(), rank, kTasks);
        return true;
      };
      std::vector<std::pair<int, int>> still_idle;
      for (const auto& [rank, capacity] : idle) {
        if (!assign(rank, capacity)) still_idle.emplace_back(rank, capacity);
      }
      idle = std::move(still_idle);
      Backoff backoff;
      for (;;) {
        {
          const std::lock_guard<std::mutex> lock(mutex);
          if (failure) abort_job(0, *failure);
          if (finished == count) return;
        }
        std::optional<Message> m = try_receive(MPI_ANY_SOURCE);
        if (!m) {
          backoff.wait();
          continue;
        }
        backoff.reset();
        Reader in(m->bytes);
        if (m->tag == kError) {
          const auto code = in.get<std::int32_t>();
          abort_job(m->source, {code, in.get_string()});
        }
        if (m->tag != kRequest) abort_job(0, {1, "error: unexpected message from rank " + std::to_string(m->source)});
        const int capacity = static_cast<int>(in.get<std::uint32_t>());
        const auto results = in.get<std::uint64_t>();
        for (std::uint64_t r = 0; r < results; ++r) {
          const auto k = in.get<std::uint64_t>();
          deliver(k, in.get_string());
        }
        if (!assign(m->source, capacity)) idle.emplace_back(m->source, capacity);
      }
    } catch (...) {
      abort_job(0, failure_of(std::current_exception()));
    }
  });

  // 2. Rank 0's own threads take tasks from the same list.
  parallel_for(static_cast<std::size_t>(threads), threads, [&](std::size_t) {
    while (const std::optional<std::size_t> k = take()) {
      try {
        deliver(*k, work(inputs[*k]));
      } catch (...) {
        const std::lock_guard<std::mutex> lock(mutex);
        if (!failure) failure = failure_of(std::current_exception());
      }
    }
  });
  communication.join();
}

void TaskFarm::Impl::finish() {
  if (!session.distributed()) return;
  int stopped = 0;
  for (const auto& entry : idle) {
    send({}, entry.first, kStop);
    ++stopped;
  }
  idle.clear();
  while (stopped < session.size() - 1) {
    const Message m = wait_receive(MPI_ANY_SOURCE);
    if (m.tag == kError) {
      Reader in(m.bytes);
      const auto code = in.get<std::int32_t>();
      abort_job(m.source, {code, in.get_string()});
    }
    send({}, m.source, kStop);
    ++stopped;
  }
}

// ---------------------------------------------------------------------------------------------------------
// Ranks > 0

void serve(const Session& session, const Work& work, int threads) {
  if (!session.distributed() || session.rank() == 0) return;
  threads = std::max(threads, 1);
  Writer request;
  request.put<std::uint32_t>(static_cast<std::uint32_t>(threads)).put<std::uint64_t>(0);
  send(request.take(), 0, kRequest);
  for (;;) {
    const Message m = wait_receive(0);
    if (m.tag == kStop) return;
    Reader in(m.bytes);
    const auto n = static_cast<std::size_t>(in.get<std::uint64_t>());
    std::vector<std::uint64_t> tasks(n);
    std::vector<Bytes> inputs(n), results(n);
    for (std::size_t i = 0; i < n; ++i) {
      tasks[i] = in.get<std::uint64_t>();
      inputs[i] = in.get_string();
    }
    try {
      parallel_for(n, threads, [&](std::size_t i) { results[i] = work(inputs[i]); });
    } catch (...) {
      const Failure f = failure_of(std::current_exception());
      Writer error;
      error.put<std::int32_t>(f.code).put_string(f.message);
      send(error.take(), 0, kError);
      wait_receive(0);  // rank 0 ends the job
      std::abort();
    }
    Writer reply;
    reply.put<std::uint32_t>(static_cast<std::uint32_t>(threads)).put<std::uint64_t>(n);
    for (std::size_t i = 0; i < n; ++i) reply.put<std::uint64_t>(tasks[i]).put_string(results[i]);
    send(reply.take(), 0, kRequest);
  }
}

}  // namespace mcrsim::cluster
