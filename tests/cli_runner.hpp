#pragma once
// Runs the `mcrsim` program of this build (MCRSIM_CLI) with arguments: exit status, standard output and error.
#include <sys/wait.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>

#include "temp_folder.hpp"

namespace mcrsim::test {

struct Result {
  int status = -1;
  std::string out, err;
};

// `environment` (e.g. "MCRSIM_SHARED_DIR=/x") is put before the program; standard error goes through `err`.
inline Result run_cli(const std::string& arguments, const std::filesystem::path& err,
                      const std::string& environment = "") {
  const std::string command =
      environment + " '" + std::string(MCRSIM_CLI) + "' " + arguments + " 2>'" + err.string() + "'";
  Result r;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return r;
  char buffer[4096];
  std::size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0) r.out.append(buffer, n);
  const int status = ::pclose(pipe);
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(err);
  r.err.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  return r;
}

inline Result run(const std::string& arguments) { return run_cli(arguments, temp_file("cli_stderr.txt")); }

}  // namespace mcrsim::test
