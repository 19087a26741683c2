#pragma once
// A temporary folder of this test process, removed when the process ends. ctest runs every test case as its own
// process, and cases run in parallel (ctest -j) must not overwrite each other's files.
#include <filesystem>
#include <string>
#include <system_error>
#include <unistd.h>

namespace mcrsim::test {

inline const std::filesystem::path& process_temp_folder() {
  struct Folder {
    std::filesystem::path path = std::filesystem::temp_directory_path() / ("mcrsim_test_" + std::to_string(::getpid()));
    Folder() { std::filesystem::create_directories(path); }
    ~Folder() {
      std::error_code ignored;
      std::filesystem::remove_all(path, ignored);
    }
  };
  static const Folder folder;
  return folder.path;
}

// A file (or folder) name in the process's temporary folder.
inline std::filesystem::path temp_file(const std::string& name) { return process_temp_folder() / name; }

// An empty folder at that name (emptied if a test of this process used it before).
inline std::filesystem::path fresh_folder(const std::string& name) {
  const std::filesystem::path dir = temp_file(name);
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace mcrsim::test
