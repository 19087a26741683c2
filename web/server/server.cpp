#include "server.hpp"

#include <atomic>
#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

#include "mcrsim/core/error.hpp"
#include "pacer.hpp"
#include "static_files.hpp"

namespace mcrsim::web {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace asio = boost::asio;
using tcp = asio::ip::tcp;
using nlohmann::json;

namespace {

constexpr std::size_t kInboxLimit = 256;  // client messages waiting for the next step boundary
constexpr std::size_t kReadChunk = 16 * 1024;

SharedText share(std::string s) { return std::make_shared<const std::string>(std::move(s)); }

double wall_seconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::string dump(const json& j) { return j.dump(-1, ' ', false, json::error_handler_t::replace); }

}  // namespace

class WsClient;

// The network side's view of the session: the clients (only touched on the network thread), the latest
// scene and mesh, and the inbox to the simulation thread.
class Hub {
 public:
  explicit Hub(asio::io_context& io) : io_(io), repeat_timer_(io) {}

  struct Inbound {
    int client;
    ClientMessage message;
  };

  // Network thread.
  int next_id() { return ++last_id_; }
  void join(const std::shared_ptr<WsClient>& client);
  void leave(int id);
  bool controls(int id) const { return controller_ == id; }
  // False when the inbox is full.
  bool forward(int id, ClientMessage message) {
    {
      std::lock_guard lock(inbox_mutex_);
      if (inbox_.size() >= kInboxLimit) return false;
      inbox_.push_back({id, std::move(message)});
    }
    wake_.notify_one();
    return true;
  }
  SharedText mesh() const { return mesh_; }

  // Simulation thread.
  void publish_scene(SharedText scene, SharedText mesh) {
    asio::post(io_, [this, scene, mesh] {
      scene_ = scene;
      mesh_ = mesh;
      broadcast(scene, false);
    });
  }
  void publish_state(SharedText state) {
    {
      std::lock_guard lock(state_mutex_);
      latest_state_ = std::move(state);
    }
    if (state_posted_.exchange(true)) return;
    asio::post(io_, [this] {
      SharedText s;
      {
        std::lock_guard lock(state_mutex_);
        s = std::move(latest_state_);
      }
      state_posted_ = false;
      if (s) {
        last_state_ = s;
        last_state_at_ = std::chrono::steady_clock::now();
        broadcast(s, true);
      }
    });
  }
  // Network thread, every `interval`: a step that takes longer than that (a hard contact state, cut into
  // many smaller steps) delays the next state; the latest one is sent again meanwhile, so that clients
  // still get states at the contract's rate.
  void repeat_states(std::chrono::steady_clock::duration interval) {
    repeat_timer_.expires_after(interval);
    repeat_timer_.async_wait([this, interval](boost::system::error_code ec) {
      if (ec) return;
      if (last_state_ && std::chrono::steady_clock::now() - last_state_at_ >= interval) {
        last_state_at_ = std::chrono::steady_clock::now();
        broadcast(last_state_, true);
      }
      repeat_states(interval);
    });
  }
  void reply(int id, SharedText text) {
    asio::post(io_, [this, id, text] { send_to(id, text, false); });
  }
  // Waits until a message arrives, `until` (wall seconds) or stop.
  std::vector<Inbound> wait(double until, const std::atomic<bool>& stop) {
    std::unique_lock lock(inbox_mutex_);
    const auto deadline = std::chrono::steady_clock::time_point(
        std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(until)));
    wake_.wait_until(lock, deadline, [&] { return !inbox_.empty() || stop; });
    std::vector<Inbound> taken(std::make_move_iterator(inbox_.begin()), std::make_move_iterator(inbox_.end()));
    inbox_.clear();
    return taken;
  }
  void wake() { wake_.notify_all(); }

 private:
  void broadcast(const SharedText& text, bool droppable);
  void send_to(int id, const SharedText& text, bool droppable);

  asio::io_context& io_;
  int last_id_ = 0;
  int controller_ = 0;
  std::map<int, std::weak_ptr<WsClient>> clients_;  // by id: the order they joined
  SharedText scene_, mesh_;
  SharedText last_state_;
  std::chrono::steady_clock::time_point last_state_at_;
  asio::steady_timer repeat_timer_;
  std::mutex state_mutex_;
  SharedText latest_state_;
  std::atomic<bool> state_posted_{false};
  std::mutex inbox_mutex_;
  std::condition_variable wake_;
  std::deque<Inbound> inbox_;
};

// One WebSocket connection.
class WsClient : public std::enable_shared_from_this<WsClient> {
 public:
  WsClient(tcp::socket socket, Hub& hub) : ws_(std::move(socket)), hub_(hub), id_(hub.next_id()) {}
  int id() const { return id_; }

  void start(http::request<http::string_body> request) {
    // A small kernel send buffer: a client that reads slowly fills it soon, and then its states are dropped in
    // the send queue (newest kept) instead of piling up seconds old in the socket.
    beast::error_code ignored;
    beast::get_lowest_layer(ws_).socket().set_option(asio::socket_base::send_buffer_size(64 * 1024), ignored);
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    ws_.read_message_max(0);  // any size is read (and discarded past the protocol's limit), then refused
    ws_.async_accept(request, [self = shared_from_this()](beast::error_code ec) {
      if (ec) return;
      self->hub_.join(self);
      self->read();
    });
  }

  void send(const SharedText& text, bool droppable) {
    if (closed_) return;
    if (!queue_.push(text, droppable)) {
      // Too far behind on messages that cannot be dropped: this client cannot be served.
      closed_ = true;
      beast::get_lowest_layer(ws_).socket().close();
      return;
    }
    if (!writing_) write_next();
  }

 private:
  void read() {
    ws_.async_read_some(buffer_, kReadChunk,
                        [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_read(ec); });
  }

  void on_read(beast::error_code ec) {
    if (ec) {
      closed_ = true;
      hub_.leave(id_);
      return;
    }
    if (buffer_.size() > kMaxMessageBytes) {
      oversize_ += buffer_.size();
      buffer_.consume(buffer_.size());
    }
    if (ws_.is_message_done()) {
      if (oversize_ > 0) {
        send(share(error_message("message of " + std::to_string(oversize_ + buffer_.size()) +
                                 " bytes refused: at most 65536 bytes")),
             false);
      } else if (!ws_.got_text()) {
        send(share(error_message("binary message refused: expected a text message with a JSON object")), false);
      } else {
        handle(beast::buffers_to_string(buffer_.data()));
      }
      oversize_ = 0;
      buffer_.consume(buffer_.size());
    }
    read();
  }

  void handle(const std::string& text) {
    Parsed parsed = parse_client_message(text);
    if (!parsed.message) {
      send(share(error_message(parsed.error)), false);
    } else if (!hub_.controls(id_)) {
      send(share(error_message(
               "this client is watching: another client has control (it passes on when that one leaves)")),
           false);
    } else if (!hub_.forward(id_, std::move(*parsed.message))) {
      send(share(error_message("too many messages at once: message dropped")), false);
    }
  }

  void write_next() {
    writing_ = true;
    current_ = queue_.pop();
    ws_.text(true);
    ws_.async_write(asio::buffer(*current_), [self = shared_from_this()](beast::error_code ec, std::size_t) {
      self->writing_ = false;
      self->current_.reset();
      if (ec) {
        self->closed_ = true;
        return;
      }
      if (!self->queue_.empty() && !self->closed_) self->write_next();
    });
  }

  websocket::stream<beast::tcp_stream> ws_;
  Hub& hub_;
  int id_;
  beast::flat_buffer buffer_;
  std::size_t oversize_ = 0;
  SendQueue queue_;
  SharedText current_;
  bool writing_ = false;
  bool closed_ = false;
};

void Hub::join(const std::shared_ptr<WsClient>& client) {
  clients_[client->id()] = client;
  if (controller_ == 0) controller_ = client->id();
  client->send(
      share(
          dump({{"type", "hello"}, {"client", client->id()}, {"role", controls(client->id()) ? "control" : "watch"}})),
      false);
  if (scene_) client->send(scene_, false);
}

void Hub::leave(int id) {
  clients_.erase(id);
  if (controller_ != id) return;
  controller_ = 0;
  for (auto it = clients_.begin(); it != clients_.end() && controller_ == 0; ++it) {
    if (auto c = it->second.lock()) {
      controller_ = c->id();
      c->send(share(dump({{"type", "role"}, {"role", "control"}})), false);
    }
  }
}

void Hub::broadcast(const SharedText& text, bool droppable) {
  for (auto it = clients_.begin(); it != clients_.end();) {
    if (auto c = it->second.lock()) {
      c->send(text, droppable);
      ++it;
    } else {
      it = clients_.erase(it);
    }
  }
}

void Hub::send_to(int id, const SharedText& text, bool droppable) {
  const auto it = clients_.find(id);
  if (it == clients_.end()) return;
  if (auto c = it->second.lock()) c->send(text, droppable);
}

// One HTTP connection: static files, the mesh, and the upgrade to the WebSocket.
class HttpConnection : public std::enable_shared_from_this<HttpConnection> {
 public:
  HttpConnection(tcp::socket socket, Hub& hub, const std::filesystem::path& page_dir)
      : stream_(std::move(socket)), hub_(hub), page_dir_(page_dir) {}

  void read() {
    parser_.emplace();
    parser_->header_limit(16 * 1024);
    parser_->body_limit(16 * 1024);
    stream_.expires_after(std::chrono::seconds(30));
    http::async_read(stream_, buffer_, *parser_,
                     [self = shared_from_this()](beast::error_code ec, std::size_t) { self->on_read(ec); });
  }

 private:
  void on_read(beast::error_code ec) {
    if (ec) {
      beast::error_code ignored;
      stream_.socket().shutdown(tcp::socket::shutdown_both, ignored);
      return;
    }
    const auto& request = parser_->get();
    const std::string target(request.target());
    const std::string path = target.substr(0, target.find('?'));
    if (websocket::is_upgrade(request) && path == "/ws") {
      stream_.expires_never();
      std::make_shared<WsClient>(stream_.release_socket(), hub_)->start(parser_->release());
      return;
    }
    respond(request);
  }

  void respond(const http::request<http::string_body>& request) {
    auto response = std::make_shared<http::response<http::string_body>>();
    response->version(request.version());
    response->keep_alive(request.keep_alive());
    response->set(http::field::server, "mcrsim");
    response->set("X-Content-Type-Options", "nosniff");
    const std::string target(request.target());
    const std::string path = target.substr(0, target.find('?'));
    const auto text = [&](http::status status, const std::string& body) {
      response->result(status);
      response->set(http::field::content_type, "text/plain; charset=utf-8");
      response->body() = body + "\n";
    };
    if (request.method() != http::verb::get && request.method() != http::verb::head) {
      text(http::status::method_not_allowed, "only GET and HEAD");
    } else if (path == "/ws") {
      text(http::status::upgrade_required, "a WebSocket endpoint");
    } else if (path == "/mesh.bin") {
      if (const SharedText mesh = hub_.mesh()) {
        response->result(http::status::ok);
        response->set(http::field::content_type, "application/octet-stream");
        response->set(http::field::cache_control, "no-store");
        response->body() = *mesh;
      } else {
        text(http::status::not_found, "this scene has no environment mesh");
      }
    } else if (const auto file = resolve_static_file(page_dir_, target)) {
      std::ifstream in(*file, std::ios::binary);
      std::ostringstream body;
      body << in.rdbuf();
      response->result(http::status::ok);
      response->set(http::field::content_type, content_type(*file));
      response->set(http::field::cache_control, "no-cache");
      response->body() = body.str();
    } else if (path == "/" || path == "/index.html") {
      text(http::status::service_unavailable,
           "the page was not built (node and npm are needed when building mcrsim); the WebSocket at /ws works");
    } else {
      text(http::status::not_found, "not found");
    }
    response->prepare_payload();
    if (request.method() == http::verb::head) response->body().clear();
    http::async_write(stream_, *response, [self = shared_from_this(), response](beast::error_code ec, std::size_t) {
      if (ec || !response->keep_alive()) {
        beast::error_code ignored;
        self->stream_.socket().shutdown(tcp::socket::shutdown_both, ignored);
        return;
      }
      self->buffer_.consume(self->buffer_.size());
      self->read();
    });
  }

  beast::tcp_stream stream_;
  Hub& hub_;
  const std::filesystem::path& page_dir_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
};

struct Server::Impl {
  explicit Impl(ServerOptions o) : options(std::move(o)), session(options.session), hub(io), acceptor(io), signals(io) {
    try {
      const tcp::endpoint endpoint(asio::ip::make_address(options.host), options.port);
      acceptor.open(endpoint.protocol());
      acceptor.set_option(asio::socket_base::reuse_address(true));
      acceptor.bind(endpoint);
      acceptor.listen();
    } catch (const boost::system::system_error& e) {
      throw InputError("--host " + options.host + " --port " + std::to_string(options.port), "",
                       std::string("an IP address of this machine and a free port (") + e.what() + ")");
    }
  }

  void accept() {
    acceptor.async_accept([this](beast::error_code ec, tcp::socket socket) {
      if (!acceptor.is_open()) return;
      if (!ec) std::make_shared<HttpConnection>(std::move(socket), hub, options.page_dir)->read();
      accept();
    });
  }

  // The simulation thread: messages at step boundaries, steps paced to the wall clock, states at the rate.
  void simulate() {
    try {
      run_simulation();
    } catch (const std::exception& e) {
      // Nothing here is expected to throw (steps that fail stop the run inside the session); should anything,
      // the server stops with the reason instead of terminating.
      std::cerr << "mcrsim serve: the simulation thread stopped: " << e.what() << std::endl;
      io.stop();
    }
  }

  void run_simulation() {
    Pacer pacer(1.0);
    double speed = 1.0;
    const double period = 1.0 / options.state_rate;
    std::deque<std::pair<double, long>> step_samples;  // (wall, steps) over the last second
    std::deque<double> state_times;
    double next_state = wall_seconds(), last_flush = next_state;
    long steps = 0;
    hub.publish_scene(share(dump(session.scene_message())), session.mesh());
    pacer.anchor(wall_seconds(), session.simulation().time());
    std::vector<Hub::Inbound> inbox;
    while (!stop) {
      double now = wall_seconds();
      // 1. Messages, at this step boundary.
      for (Hub::Inbound& in : inbox) {
        if (const auto* s = std::get_if<SpeedMessage>(&in.message)) {
          speed = s->factor;
          pacer.set_factor(speed, now, session.simulation().time());
          pacer.clear_samples();
          continue;
        }
        const std::uint64_t generation = session.generation();
        const bool paused = session.paused();
        std::string error;
        try {
          error = session.apply(in.message);
        } catch (const std::exception& e) {
          error = e.what();
        }
        if (!error.empty()) hub.reply(in.client, share(error_message(error)));
        if (session.generation() != generation) hub.publish_scene(share(dump(session.scene_message())), session.mesh());
        if (session.generation() != generation || paused != session.paused()) {
          pacer.anchor(now, session.simulation().time());
          pacer.clear_samples();
        }
      }
      // 2. The steps that are due, for at most one state period.
      if (session.running()) {
        const double budget_end = now + period;
        const double dt = session.simulation().time_step();
        for (double w = now; w < budget_end && session.running() && pacer.due(w, session.simulation().time(), dt);
             w = wall_seconds()) {
          session.step();
          ++steps;
        }
      } else {
        pacer.anchor(now, session.simulation().time());
      }
      // 3. The state, at the state rate.
      now = wall_seconds();
      if (now >= next_state) {
        // A fixed cadence (not `period` after the last state, which adds each wake-up's latency to the period).
        next_state = std::max(next_state + period, now);
        pacer.sample(now, session.simulation().time());
        step_samples.emplace_back(now, steps);
        while (step_samples.size() > 2 && step_samples.front().first < now - 1.0) step_samples.pop_front();
        state_times.push_back(now);
        while (!state_times.empty() && state_times.front() < now - 1.0) state_times.pop_front();
        Telemetry t;
        t.speed = speed;
        t.real_time_factor = pacer.achieved();
        const double span = step_samples.back().first - step_samples.front().first;
        t.steps_per_second =
            span > 0 ? static_cast<double>(step_samples.back().second - step_samples.front().second) / span : 0.0;
        t.state_rate = static_cast<double>(state_times.size());
        hub.publish_state(share(dump(session.state_message(t))));
      }
      if (now - last_flush > 1.0) {
        session.flush_record();
        last_flush = now;
      }
      // 4. Until the next step or state falls due, or a message arrives.
      double until = next_state;
      if (session.running())
        until = std::min(until, pacer.due_at(session.simulation().time(), session.simulation().time_step()));
      inbox = hub.wait(until, stop);
    }
    session.flush_record();
  }

  ServerOptions options;
  asio::io_context io;
  TrainingSession session;
  Hub hub;
  tcp::acceptor acceptor;
  asio::signal_set signals;
  std::atomic<bool> stop{false};
};

Server::Server(ServerOptions options) : impl_(std::make_unique<Impl>(std::move(options))) {}
Server::~Server() = default;

unsigned short Server::port() const { return impl_->acceptor.local_endpoint().port(); }

void Server::run() {
  Impl& s = *impl_;
  if (s.options.handle_signals) {
    s.signals.add(SIGINT);
    s.signals.add(SIGTERM);
    s.signals.async_wait([this](beast::error_code ec, int) {
      if (!ec) stop();
    });
  }
  s.accept();
  s.hub.repeat_states(std::chrono::milliseconds(30));  // at least 33 states per second
  std::thread simulation([&s] { s.simulate(); });
  s.io.run();
  s.stop = true;
  s.hub.wake();
  simulation.join();
}

void Server::stop() {
  impl_->stop = true;
  impl_->hub.wake();
  impl_->io.stop();
}

}  // namespace mcrsim::web
