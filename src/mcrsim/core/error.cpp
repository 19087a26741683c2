#include "mcrsim/core/error.hpp"

namespace mcrsim {
namespace {
std::string compose(const std::string& file, const std::string& key, const std::string& expected) {
  std::string message = file.empty() ? std::string("input") : file;
  if (!key.empty()) message += ": " + key;
  message += ": " + expected;
  return message;
}
}  // namespace

InputError::InputError(std::string file, std::string key, std::string expected)
    : std::runtime_error(compose(file, key, expected)),
      file_(std::move(file)),
      key_(std::move(key)),
      expected_(std::move(expected)) {}

}  // namespace mcrsim
