#pragma once
// The subcommands of `mcrsim`. Each cmd_*.cpp registers itself with MCRSIM_REGISTER_COMMAND; its factory
// adds the options to the parent app and returns the function that runs the command. That function returns
// the exit status: 0 ok, 2 bad input, 3 simulation failure.
#include <CLI/CLI.hpp>
#include <functional>
#include <utility>
#include <vector>

namespace mcrsim::app {

using Runner = std::function<int()>;
using Command = std::pair<CLI::App*, Runner>;
using CommandFactory = Command (*)(CLI::App& parent);

struct RegisteredCommand {
  int order;  // position in `mcrsim --help`
  CommandFactory factory;
};

std::vector<RegisteredCommand>& command_registry();

inline bool register_command(int order, CommandFactory factory) {
  command_registry().push_back({order, factory});
  return true;
}

// Runs `body`, turning mcrsim's errors into one message on stderr and an exit status.
int guarded(const std::function<int()>& body);

}  // namespace mcrsim::app

#define MCRSIM_REGISTER_COMMAND(order, factory) \
  [[maybe_unused]] static const bool mcrsim_registered_##factory = ::mcrsim::app::register_command(order, factory)
