// mcrsim serve SCENE.yaml [--host 127.0.0.1] [--port 8080] [--record DIR]: the interactive training simulator.
// The page at http://HOST:PORT/, the session's WebSocket at /ws (docs/serve.md).
#include <cstdio>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "server.hpp"

namespace mcrsim::app {
namespace {

struct ServeOptions {
  std::string scene;
  std::string host = "127.0.0.1";
  int port = 8080;
  std::string record;
  std::string scenes = MCRSIM_SCENES_DIR;
  std::string page = MCRSIM_PAGE_DIR;
  double state_rate = 60.0;
};

int serve(const ServeOptions& o) {
  web::ServerOptions options;
  options.host = o.host;
  options.port = static_cast<unsigned short>(o.port);
  options.page_dir = o.page;
  options.state_rate = o.state_rate;
  options.session.scene_file = o.scene;
  options.session.scenes_dir = o.scenes;
  if (!o.record.empty()) options.session.record_dir = o.record;
  const auto server = std::make_unique<web::Server>(options);  // a bad scene, folder or address: InputError
  std::cout << "mcrsim serve: http://" << o.host << ":" << server->port() << "/ (WebSocket /ws), scene " << o.scene
            << (o.record.empty() ? "" : ", recording into " + o.record) << "; Ctrl-C stops" << std::endl;
  server->run();
  std::cout << "mcrsim serve: stopped" << std::endl;
  return 0;
}

Command add_serve_command(CLI::App& parent) {
  auto options = std::make_shared<ServeOptions>();
  CLI::App* cmd =
      parent.add_subcommand("serve", "Interactive training simulator in the browser (page and WebSocket /ws)");
  cmd->add_option("scene", options->scene, "Scene YAML file")->required()->check(CLI::ExistingFile);
  cmd->add_option("--host", options->host, "Address to listen on (localhost by default)")->capture_default_str();
  cmd->add_option("--port", options->port, "TCP port (0: any free port, printed at start)")
      ->capture_default_str()
      ->check(CLI::Range(0, 65535));
  cmd->add_option("--record", options->record,
                  "Record every run's applied inputs into this folder (inputs_applied.csv, tip.csv, session.json)");
  cmd->add_option("--scenes", options->scenes, "Folder of the scenes the page can switch to")
      ->capture_default_str()
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--page", options->page, "Folder of the bundled page")->capture_default_str();
  cmd->add_option("--state-rate", options->state_rate, "State messages per second")
      ->capture_default_str()
      ->check(CLI::Range(30.0, 240.0));
  return {cmd, [options] { return serve(*options); }};
}

}  // namespace

MCRSIM_REGISTER_COMMAND(95, add_serve_command);

}  // namespace mcrsim::app
