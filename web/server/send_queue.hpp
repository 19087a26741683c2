#pragma once
// A client's outgoing messages. States are superseded by the next one, so a slow client gets fewer of them
// instead of a growing backlog: at most `max_states` wait, the oldest dropped first. Other messages (the
// scene, errors, roles) are never dropped but are bounded too; past `max_others` the client is too far behind
// to serve and the caller disconnects it. Memory per client is therefore bounded.
#include <cstddef>
#include <deque>
#include <memory>
#include <string>

namespace mcrsim::web {

using SharedText = std::shared_ptr<const std::string>;

class SendQueue {
 public:
  explicit SendQueue(std::size_t max_states = 2, std::size_t max_others = 64)
      : max_states_(max_states), max_others_(max_others) {}

  // Queues a message; false when a non-droppable message does not fit (the client should be dropped).
  bool push(SharedText message, bool droppable) {
    if (droppable) {
      if (states_ == max_states_) drop_oldest_state();
      ++states_;
    } else {
      if (queue_.size() - states_ >= max_others_) return false;
    }
    queue_.push_back({std::move(message), droppable});
    return true;
  }
  bool empty() const { return queue_.empty(); }
  std::size_t size() const { return queue_.size(); }
  std::size_t dropped() const { return dropped_; }
  // The next message to write; it leaves the queue (and cannot be dropped any more) when taken.
  SharedText pop() {
    Entry e = std::move(queue_.front());
    queue_.pop_front();
    if (e.droppable) --states_;
    return e.text;
  }

 private:
  struct Entry {
    SharedText text;
    bool droppable;
  };
  void drop_oldest_state() {
    for (auto it = queue_.begin(); it != queue_.end(); ++it) {
      if (it->droppable) {
        queue_.erase(it);
        --states_;
        ++dropped_;
        return;
      }
    }
  }

  std::size_t max_states_, max_others_;
  std::size_t states_ = 0, dropped_ = 0;
  std::deque<Entry> queue_;
};

}  // namespace mcrsim::web
