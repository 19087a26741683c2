#pragma once
// The message of the InputError a piece of code throws ("no InputError" when it throws none), for tests of what an
// error says.
#include <functional>
#include <string>

#include "mcrsim/core/error.hpp"

namespace mcrsim::test {

inline std::string input_error_message(const std::function<void()>& body) {
  try {
    body();
  } catch (const InputError& e) {
    return e.what();
  }
  return "no InputError";
}

}  // namespace mcrsim::test
