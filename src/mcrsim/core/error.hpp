#pragma once
// Errors at the edges of mcrsim. Library code throws these; only apps/ turns them into exit codes.
#include <stdexcept>
#include <string>

namespace mcrsim {

// Bad user input: a file, a key and what was expected. The command-line program exits with status 2.
class InputError : public std::runtime_error {
 public:
  InputError(std::string file, std::string key, std::string expected);

  const std::string& file() const { return file_; }
  const std::string& key() const { return key_; }
  const std::string& expected() const { return expected_; }

 private:
  std::string file_;
  std::string key_;
  std::string expected_;
};

// A simulation that cannot go on (Newton failure after retries, NaN, energy blow-up).
class SimulationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace mcrsim
