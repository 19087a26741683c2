#include "mcrsim/analysis/comparison_plot.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

extern char** environ;

namespace mcrsim::analysis {
namespace {

// Exit status by which plot_compare.py says that matplotlib cannot be imported.
constexpr int kNoMatplotlibStatus = 3;
// Exit status of a spawned shell-less child whose exec failed (posix_spawn reports it this way on glibc).
constexpr int kExecFailedStatus = 127;

std::string read_log(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  std::string s = text.str();
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  return s;
}

}  // namespace

std::filesystem::path comparison_plot_script() {
  if (const char* env = std::getenv("MCRSIM_PLOT_COMPARE_SCRIPT"); env != nullptr && *env != '\0') return env;
  return std::filesystem::path(MCRSIM_PLOT_COMPARE_SCRIPT);
}

std::string plot_python() {
  if (const char* env = std::getenv("MCRSIM_PYTHON"); env != nullptr && *env != '\0') return env;
  if (::access("/usr/bin/python3", X_OK) == 0) return "/usr/bin/python3";
  return "python3";
}

PlotOutcome run_comparison_plot(const std::filesystem::path& dir) {
  PlotOutcome outcome;
  const std::string python = plot_python();
  const std::string script = comparison_plot_script().string();
  const std::string folder = dir.string();
  const std::string log = (dir / "plot_log.txt").string();
  if (!std::filesystem::exists(script)) {
    outcome.message = "the plotting script " + script + " is missing";
    return outcome;
  }

  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  std::vector<std::string> args{python, script, folder};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int spawn_error = posix_spawnp(&pid, python.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawn_error != 0) {
    outcome.status = PlotOutcome::Status::no_python;
    outcome.message = "cannot run " + python + " (" + std::strerror(spawn_error) +
                      "); install python3 and python3-matplotlib to draw the plots";
    return outcome;
  }
  int wait_status = 0;
  while (::waitpid(pid, &wait_status, 0) < 0) {
    if (errno != EINTR) {
      outcome.message = std::string("waiting for the plotting script failed: ") + std::strerror(errno);
      return outcome;
    }
  }
  const int code = WIFEXITED(wait_status) ? WEXITSTATUS(wait_status) : -1;
  const std::string output = read_log(log);
  if (code == 0) {
    outcome.status = PlotOutcome::Status::drawn;
  } else if (code == kNoMatplotlibStatus) {
    outcome.status = PlotOutcome::Status::no_matplotlib;
    outcome.message = python + " cannot import matplotlib (install Debian's python3-matplotlib): " + output;
  } else if (code == kExecFailedStatus) {
    outcome.status = PlotOutcome::Status::no_python;
    outcome.message = "cannot run " + python + "; install python3 and python3-matplotlib to draw the plots";
  } else {
    outcome.message = "the plotting script failed (status " + std::to_string(code) + "): " + output;
  }
  return outcome;
}

}  // namespace mcrsim::analysis
