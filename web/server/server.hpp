#pragma once
// `mcrsim serve`: the page over HTTP and the session over a WebSocket at /ws, on one port.
// Two threads: the network (Boost.Asio, every socket) and the simulation (steps, pacing, messages). They meet
// in two places only: checked client messages go to the simulation through an inbox, and its messages go to
// the network as shared immutable texts (states through a single latest-state slot, so that a slow network
// never queues states up).
#include <filesystem>
#include <memory>
#include <string>

#include "training_session.hpp"

namespace mcrsim::web {

struct ServerOptions {
  std::string host = "127.0.0.1";
  unsigned short port = 8080;      // 0: any free port (see Server::port())
  std::filesystem::path page_dir;  // the bundled page; files are served from this folder only
  SessionOptions session;
  double state_rate = 60.0;    // state messages per wall second (at least 30 by contract)
  bool handle_signals = true;  // SIGINT and SIGTERM stop run()
};

class Server {
 public:
  // Builds the session and binds the port; throws InputError for a bad scene, std::system_error when the
  // address cannot be bound.
  explicit Server(ServerOptions options);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  unsigned short port() const;
  // Serves until stop() (from any thread) or a signal; the record is flushed before it returns.
  void run();
  void stop();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mcrsim::web
