// mcrsim: simulator of magnetic continuum robots. This file only wires the subcommands together.
#include <algorithm>
#include <iostream>
#include <vector>

#include "commands.hpp"
#include "mcrsim/core/error.hpp"

namespace mcrsim::app {

std::vector<RegisteredCommand>& command_registry() {
  static std::vector<RegisteredCommand> registry;
  return registry;
}

int guarded(const std::function<int()>& body) {
  try {
    return body();
  } catch (const InputError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return 2;
  } catch (const SimulationError& e) {
    std::cerr << "simulation failed: " << e.what() << "\n";
    return 3;
  }
}

}  // namespace mcrsim::app

int main(int argc, char** argv) {
  using namespace mcrsim::app;
  CLI::App app{"mcrsim: simulator of magnetic continuum robots"};
  app.require_subcommand(1);
  auto registry = command_registry();
  std::sort(registry.begin(), registry.end(),
            [](const RegisteredCommand& a, const RegisteredCommand& b) { return a.order < b.order; });
  std::vector<Command> commands;
  for (const auto& entry : registry) commands.push_back(entry.factory(app));

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int status = app.exit(e);
    return status == 0 ? 0 : 2;
  }
  for (const auto& [sub, run] : commands) {
    if (sub->parsed()) return guarded(run);
  }
  return 2;
}
