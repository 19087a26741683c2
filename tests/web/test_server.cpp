// The server over real sockets: a WebSocket client gets the scene and states, steers, is refused for bad
// messages and carries on; a second client watches; HTTP serves the page folder and nothing outside it.
#include <gtest/gtest.h>

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <fstream>
#include <thread>

#include "mcrsim/core/error.hpp"
#include "server.hpp"
#include "web_test_scene.hpp"

namespace mcrsim::web {
namespace {

namespace fs = std::filesystem;
namespace beast = boost::beast;
namespace asio = boost::asio;
using tcp = asio::ip::tcp;
using nlohmann::json;

// A server on a free port of localhost, run on its own thread, stopped at the end of the test.
struct RunningServer {
  fs::path dir;
  std::unique_ptr<Server> server;
  std::thread thread;
  explicit RunningServer(const std::string& name) {
    dir = test::web_test_scene(name);
    fs::create_directories(dir / "page");
    std::ofstream(dir / "page" / "index.html") << "<!doctype html><title>mcrsim</title>";
    std::ofstream(dir / "secret.txt") << "secret";
    ServerOptions o;
    o.port = 0;
    o.page_dir = dir / "page";
    o.handle_signals = false;
    o.session.scene_file = dir / "free_insertion.yaml";
    o.session.scenes_dir = dir;
    o.session.button_record_dir = dir / "record";
    server = std::make_unique<Server>(o);
    thread = std::thread([this] { server->run(); });
  }
  ~RunningServer() {
    server->stop();
    thread.join();
  }
  unsigned short port() const { return server->port(); }
};

// A blocking WebSocket client whose reads give up after 10 s (a broken server fails the test, never hangs it).
struct Client {
  asio::io_context io;
  beast::websocket::stream<tcp::socket> ws{io};
  explicit Client(unsigned short port) {
    ws.next_layer().connect(tcp::endpoint(asio::ip::make_address("127.0.0.1"), port));
    const timeval timeout{10, 0};
    setsockopt(ws.next_layer().native_handle(), SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
    ws.handshake("127.0.0.1", "/ws");
  }
  void send(const std::string& text) {
    ws.text(true);
    ws.write(asio::buffer(text));
  }
  json next() {
    beast::flat_buffer buffer;
    ws.read(buffer);
    return json::parse(beast::buffers_to_string(buffer.data()));
  }
  // The next message of `type`, skipping others (states arrive all the time).
  json next(const std::string& type) {
    for (int i = 0; i < 2000; ++i) {
      json j = next();
      if (j["type"] == type) return j;
    }
    throw std::runtime_error("no " + type + " message");
  }
};

TEST(Server, StreamsStatesAndTakesCommands) {
  RunningServer server("server_stream");
  Client c(server.port());
  const json hello = c.next();
  EXPECT_EQ(hello["type"], "hello");
  EXPECT_EQ(hello["role"], "control");
  const json scene = c.next("scene");
  EXPECT_EQ(scene["name"], "web-test-free-insertion");
  const json first = c.next("state");
  EXPECT_EQ(first["nodes"].size(), 16u);
  c.send(R"({"type":"command","field":[0,0,0.02],"insertion_speed":0.02})");
  c.send(R"({"type":"speed","factor":0})");  // as fast as possible
  json state;
  for (int i = 0; i < 2000; ++i) {
    state = c.next("state");
    if (state["inserted_length"].get<double>() > 0.06) break;
  }
  EXPECT_GT(state["inserted_length"].get<double>(), 0.06);
  EXPECT_EQ(state["field"], json::array({0.0, 0.0, 0.02}));
  EXPECT_GT(state["t"].get<double>(), first["t"].get<double>());
  EXPECT_EQ(state["speed"], 0.0);
  // Paused, the simulated time stands still while states go on.
  c.send(R"({"type":"pause"})");
  double t = 0.0;
  for (int i = 0; i < 200; ++i) {
    state = c.next("state");
    if (state["paused"] == true) break;
  }
  ASSERT_EQ(state["paused"], true);
  t = state["t"].get<double>();
  for (int i = 0; i < 3; ++i) EXPECT_EQ(c.next("state")["t"].get<double>(), t);
}

TEST(Server, BadMessagesAreAnsweredAndChangeNothing) {
  RunningServer server("server_bad");
  Client c(server.port());
  c.next("scene");
  c.send(R"({"type":"pause"})");
  json paused = c.next("state");
  for (int i = 0; i < 200 && paused["paused"] != true; ++i) paused = c.next("state");
  ASSERT_EQ(paused["paused"], true);
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"{{garbage", "not valid JSON"},
      {R"({"type":"warp"})", "unknown message type"},
      {R"({"type":"command","field":[0,0,"x"]})", "command.field[2]"},
      {R"({"type":"command","insertion_speed":1e999})", ""},
      {R"({"type":"scenario","name":"nowhere"})", "unknown scene"},
      {std::string(70000, ' '), "at most 65536 bytes"},
      {std::string(3 << 20, '['), "at most 65536 bytes"},  // far past the limit: read and discarded, not kept
  };
  for (const auto& [text, expected] : bad) {
    c.send(text);
    const json error = c.next("error");
    EXPECT_NE(error["message"].get<std::string>().find(expected), std::string::npos) << error["message"];
  }
  c.ws.binary(true);
  c.ws.write(asio::buffer(std::string("\x01\x02")));
  EXPECT_NE(c.next("error")["message"].get<std::string>().find("binary"), std::string::npos);
  // The session is as it was, and it still takes a good message.
  json state = c.next("state");
  EXPECT_EQ(state["t"], paused["t"]);
  EXPECT_EQ(state["inserted_length"], paused["inserted_length"]);
  EXPECT_EQ(state["command"], paused["command"]);
  EXPECT_EQ(state["paused"], true);
  c.send(R"({"type":"command","insertion_speed":0.01})");
  c.send(R"({"type":"resume"})");
  for (int i = 0; i < 2000 && state["t"] == paused["t"]; ++i) state = c.next("state");
  EXPECT_GT(state["t"].get<double>(), paused["t"].get<double>());
}

TEST(Server, OneClientControlsTheOthersWatch) {
  RunningServer server("server_roles");
  auto first = std::make_unique<Client>(server.port());
  EXPECT_EQ(first->next("hello")["role"], "control");
  Client second(server.port());
  EXPECT_EQ(second.next("hello")["role"], "watch");
  second.next("scene");
  second.send(R"({"type":"reset"})");
  EXPECT_NE(second.next("error")["message"].get<std::string>().find("watching"), std::string::npos);
  first->ws.close(beast::websocket::close_code::normal);
  first.reset();
  EXPECT_EQ(second.next("role")["role"], "control");
  second.send(R"({"type":"reset"})");
  EXPECT_EQ(second.next("scene")["type"], "scene");
}

// A raw HTTP GET of `target`: the status code.
int http_get(unsigned short port, const std::string& target, std::string* body = nullptr) {
  asio::io_context io;
  tcp::socket socket(io);
  socket.connect(tcp::endpoint(asio::ip::make_address("127.0.0.1"), port));
  // Written by hand, so that the target reaches the server exactly as given.
  const std::string request = "GET " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n";
  asio::write(socket, asio::buffer(request));
  beast::flat_buffer buffer;
  beast::http::response<beast::http::string_body> response;
  beast::http::read(socket, buffer, response);
  if (body) *body = response.body();
  return static_cast<int>(response.result_int());
}

TEST(Server, HttpServesThePageFolderOnly) {
  RunningServer server("server_http");
  std::string body;
  EXPECT_EQ(http_get(server.port(), "/", &body), 200);
  EXPECT_NE(body.find("<title>mcrsim</title>"), std::string::npos);
  for (const char* target :
       {"/../secret.txt", "/%2e%2e/secret.txt", "/..%2fsecret.txt", "/page/../../secret.txt", "/nothing.js"}) {
    EXPECT_EQ(http_get(server.port(), target, &body), 404) << target;
    EXPECT_EQ(body.find("secret"), std::string::npos) << target;
  }
  EXPECT_EQ(http_get(server.port(), "/mesh.bin"), 404);  // free space: no mesh
  EXPECT_EQ(http_get(server.port(), "/ws"), 426);
}

TEST(Server, AnAddressThatCannotBeBoundIsAnInputError) {
  RunningServer running("server_bind");
  ServerOptions o;
  o.handle_signals = false;
  o.session.scene_file = running.dir / "clamped.yaml";
  o.session.scenes_dir = running.dir;
  o.host = "not-an-address";
  EXPECT_THROW(Server{o}, InputError);
  o.host = "127.0.0.1";
  o.port = running.port();  // taken
  try {
    Server second(o);
    FAIL() << "bound a port in use";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--port " + std::to_string(running.port())), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace mcrsim::web
