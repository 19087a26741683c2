// What a farm does in every build: the launcher check and the byte reader.
#include <cstdlib>
#include <exception>
#include <stdexcept>

#include "mcrsim/cluster/task_farm.hpp"

namespace mcrsim::cluster {

bool launched_by_mpi() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMI_RANK", "PMIX_RANK"}) {
    const char* value = std::getenv(name);
    if (value != nullptr && *value != '\0') return true;
  }
  return false;
}

void check_on_all_ranks(const Session& session, const std::function<void()>& check) {
  if (!session.distributed()) {
    check();
    return;
  }
  std::exception_ptr error;
  try {
    check();
  } catch (...) {
    error = std::current_exception();
  }
  const std::vector<int> status = session.all_status(error ? 2 : 0);
  if (error && (session.rank() == 0 || status[0] == 0)) std::rethrow_exception(error);
  for (const int s : status) {
    if (s != 0) throw PeerFailed(s);
  }
}

const char* Reader::take(std::size_t n) {
  if (n > bytes_.size() - offset_) throw std::logic_error("cluster::Reader: message shorter than its contents");
  const char* p = bytes_.data() + offset_;
  offset_ += n;
  return p;
}

}  // namespace mcrsim::cluster
