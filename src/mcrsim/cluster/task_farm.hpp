#pragma once
// Independent tasks (the designs of a sweep, the candidate simulations of an identification) spread over
// the processes of an MPI job and over each process's threads.
//
// Rank 0 owns the task list and hands tasks out as ranks ask for them (dynamic balancing: tasks differ in
// cost); it also works on them itself with its own threads while a communication thread answers the other
// ranks. A task is a pure function of its input bytes, so the results, and every file rank 0 writes from
// them, do not depend on which rank or thread computed them or in which order.
//
// Without an MPI launcher (or in a build without MPI) there is one process, rank 0 of 1, and a farm is a
// plain parallel_for over the process's threads.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace mcrsim::cluster {

// A task's input or result, opaque to the farm.
using Bytes = std::string;

// True when an MPI launcher started this process (mpirun, mpiexec, srun: OMPI_COMM_WORLD_SIZE, PMI_SIZE,
// PMI_RANK or PMIX_RANK is set).
bool launched_by_mpi();
// True when this build can use MPI (MCRSIM_WITH_MPI).
bool built_with_mpi();

// The processes of this job, for the lifetime of the object: MPI is initialised on construction when an MPI
// launcher started the process, and finalised on destruction. Otherwise one process, rank 0 of 1.
// At most one Session exists at a time.
class Session {
 public:
  Session();
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }
  bool distributed() const { return size_ > 1; }
  // Every rank's `status` (index: rank), exchanged by all ranks together: so that all of them stop when one
  // of them found its inputs bad, before any of them waits for the others.
  std::vector<int> all_status(int status) const;

 private:
  int rank_ = 0;
  int size_ = 1;
  bool initialised_ = false;
};

// Thrown on the ranks that found their inputs good when another rank did not (that rank reports why): this
// one ends quietly with `status`.
struct PeerFailed : std::runtime_error {
  explicit PeerFailed(int s) : std::runtime_error("another rank of the MPI job stopped"), status(s) {}
  int status;
};

// Runs `check` (reading and checking the inputs) on every rank, then all ranks compare notes, so that they
// stop together instead of some waiting for the others: returns when every rank's check passed; otherwise
// rethrows this rank's exception where rank 0 failed too or passed (so rank 0's message, or else that of
// the failing rank, is the one printed) and throws PeerFailed on the others.
void check_on_all_ranks(const Session& session, const std::function<void()>& check);

// Computes a task's result from its input. Called on any rank, from any thread, for tasks of one farm at a
// time; it throws to stop the whole job (an InputError exits with status 2, a SimulationError with 3).
using Work = std::function<Bytes(const Bytes& input)>;
// Receives task k's result on rank 0, one call at a time, in the order the results arrive.
using Done = std::function<void(std::size_t task, Bytes result)>;

// Rank 0's side. Every other rank must be in serve() with the same kind of work.
class TaskFarm {
 public:
  // `work` computes rank 0's own tasks on `threads` threads.
  TaskFarm(const Session& session, Work work, int threads);
  // Releases the serving ranks (their serve() returns).
  ~TaskFarm();
  TaskFarm(const TaskFarm&) = delete;
  TaskFarm& operator=(const TaskFarm&) = delete;

  // Runs one task per input and returns when every result has been passed to `done`. May be called again
  // (an identification runs one round per Jacobian).
  void run(const std::vector<Bytes>& inputs, const Done& done);

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

// Ranks > 0: asks rank 0 for tasks (as many at a time as `threads`), computes them with `work` on `threads`
// threads and sends the results back, until rank 0's TaskFarm is destroyed.
void serve(const Session& session, const Work& work, int threads);

// Little-endian-agnostic packing of plain values for task inputs and results (all ranks of a job run the
// same program on the same kind of machine).
class Writer {
 public:
  template <class T>
  Writer& put(const T& value) {
    static_assert(std::is_trivially_copyable_v<T>);
    bytes_.append(reinterpret_cast<const char*>(&value), sizeof(T));
    return *this;
  }
  Writer& put_string(const std::string& text) {
    put<std::uint64_t>(text.size());
    bytes_ += text;
    return *this;
  }
  Writer& put_doubles(const double* values, std::size_t count) {
    put<std::uint64_t>(count);
    bytes_.append(reinterpret_cast<const char*>(values), count * sizeof(double));
    return *this;
  }
  Bytes take() { return std::move(bytes_); }

 private:
  Bytes bytes_;
};

class Reader {
 public:
  explicit Reader(const Bytes& bytes) : bytes_(bytes) {}
  template <class T>
  T get() {
    static_assert(std::is_trivially_copyable_v<T>);
    T value;
    std::memcpy(&value, take(sizeof(T)), sizeof(T));
    return value;
  }
  std::string get_string() {
    const auto n = get<std::uint64_t>();
    return std::string(take(n), n);
  }
  std::vector<double> get_doubles() {
    const auto n = get<std::uint64_t>();
    std::vector<double> v(n);
    if (n > 0) std::memcpy(v.data(), take(n * sizeof(double)), n * sizeof(double));
    return v;
  }
  bool at_end() const { return offset_ == bytes_.size(); }

 private:
  const char* take(std::size_t n);
  const Bytes& bytes_;
  std::size_t offset_ = 0;
};

}  // namespace mcrsim::cluster
