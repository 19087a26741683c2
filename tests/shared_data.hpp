#pragma once
// Where the tests find the outside data (../shared beside the repository). The environment variable
// MCRSIM_SHARED_DIR overrides it: CI points it at an empty folder once to check that every test that needs the
// data skips cleanly without it.
#include <cstdlib>
#include <filesystem>

namespace mcrsim::test {

inline std::filesystem::path shared_dir() {
  if (const char* dir = std::getenv("MCRSIM_SHARED_DIR"); dir != nullptr && *dir != '\0') return dir;
  return MCRSIM_SHARED_DIR;
}

}  // namespace mcrsim::test
