#pragma once
// A checked view of one YAML map: every read names the file and the full key path in its error, and
// finish() rejects keys nobody asked for, with a "did you mean" hint. Used by every reader of user files.
#include <yaml-cpp/yaml.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include "mcrsim/core/value_types.hpp"

namespace mcrsim {

// Closed interval a value must lie in; `what` completes "expected ..." in the error message.
struct Range {
  double min = -1e300;
  double max = 1e300;
  std::string what;  // e.g. "a diameter in metres, 1e-5 .. 0.05"
};

class YamlReader {
 public:
  // Loads a file; a missing file or bad YAML syntax is an InputError naming it.
  static YamlReader load_file(const std::string& path);
  static YamlReader from_string(const std::string& text, const std::string& file_label);
  YamlReader(YAML::Node node, std::string file, std::string path);

  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }
  // Full key path of a key of this map, e.g. "instrument.segments[1].length".
  std::string key_path(std::string_view key) const;
  const YAML::Node& node() const { return node_; }

  bool has(std::string_view key) const;

  double number(std::string_view key) const;
  double number(std::string_view key, double fallback) const;
  double number(std::string_view key, const Range& range) const;
  double number(std::string_view key, double fallback, const Range& range) const;
  int integer(std::string_view key, int fallback, int min, int max) const;
  bool boolean(std::string_view key, bool fallback) const;
  std::string string(std::string_view key) const;
  std::string string(std::string_view key, const std::string& fallback) const;
  // One of `choices`; anything else is an error listing them.
  std::string choice(std::string_view key, const std::vector<std::string>& choices, const std::string& fallback) const;
  Eigen::Vector3d vector3(std::string_view key) const;
  Eigen::Vector3d vector3(std::string_view key, const Eigen::Vector3d& fallback) const;
  std::vector<double> numbers(std::string_view key) const;
  Pose pose(std::string_view key) const;  // {position, orientation}, both optional inside

  YamlReader map(std::string_view key) const;  // required
  std::optional<YamlReader> optional_map(std::string_view key) const;
  std::vector<YamlReader> sequence_of_maps(std::string_view key) const;  // required, non-empty
  std::vector<YamlReader> optional_sequence_of_maps(std::string_view key) const;

  // Throws for the first key of this map that no read asked for.
  void finish() const;

  [[noreturn]] void fail(std::string_view key, const std::string& expected) const;
  [[noreturn]] void fail_missing(std::string_view key, const std::string& expected) const;

 private:
  YAML::Node get(std::string_view key) const;  // records the key as known
  double to_number(const YAML::Node& n, std::string_view key) const;
  Eigen::Quaterniond to_quaternion(const YAML::Node& n, std::string_view key) const;

  YAML::Node node_;
  std::string file_;
  std::string path_;
  std::shared_ptr<std::set<std::string, std::less<>>> known_;
};

// Closest of `candidates` to `word` by edit distance, or "" when none is close.
std::string closest_match(std::string_view word, const std::vector<std::string>& candidates);

}  // namespace mcrsim
