#include "mcrsim/core/yaml_reader.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "mcrsim/core/error.hpp"

namespace mcrsim {

namespace {
std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0u : 1u)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

std::string describe(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull()) return "nothing";
  if (n.IsScalar()) return "'" + n.Scalar() + "'";
  if (n.IsSequence()) return "a list";
  return "a map";
}
}  // namespace

std::string closest_match(std::string_view word, const std::vector<std::string>& candidates) {
  std::string best;
  std::size_t best_distance = std::max<std::size_t>(2, word.size() / 3) + 1;
  for (const auto& c : candidates) {
    const std::size_t d = edit_distance(word, c);
    if (d < best_distance) {
      best_distance = d;
      best = c;
    }
  }
  return best;
}

YamlReader YamlReader::load_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "", "cannot open the file (does it exist?)");
  std::stringstream text;
  text << in.rdbuf();
  return from_string(text.str(), path);
}

YamlReader YamlReader::from_string(const std::string& text, const std::string& file_label) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw InputError(file_label, "", "expected valid YAML: " + std::string(e.what()));
  }
  if (!root.IsMap()) throw InputError(file_label, "", "expected a YAML map at the top level, got " + describe(root));
  return YamlReader(root, file_label, "");
}

YamlReader::YamlReader(YAML::Node node, std::string file, std::string path)
    : node_(node),
      file_(std::move(file)),
      path_(std::move(path)),
      known_(std::make_shared<std::set<std::string, std::less<>>>()) {}

std::string YamlReader::key_path(std::string_view key) const {
  if (path_.empty()) return std::string(key);
  return path_ + "." + std::string(key);
}

void YamlReader::fail(std::string_view key, const std::string& expected) const {
  throw InputError(file_, key.empty() ? path_ : key_path(key), expected);
}

void YamlReader::fail_missing(std::string_view key, const std::string& expected) const {
  // A missing key is often a misspelt one: point at the present key that is closest to it.
  std::vector<std::string> present;
  for (const auto& entry : node_) present.push_back(entry.first.as<std::string>());
  std::string hint;
  const std::string near = closest_match(key, present);
  if (!near.empty() && near != key)
    hint = "; found the unknown key '" + near + "' (did you mean '" + std::string(key) + "'?)";
  fail(key, "missing required key (expected " + expected + ")" + hint);
}

YAML::Node YamlReader::get(std::string_view key) const {
  known_->insert(std::string(key));
  return node_[std::string(key)];
}

bool YamlReader::has(std::string_view key) const {
  const YAML::Node n = get(key);
  return n.IsDefined() && !n.IsNull();
}

double YamlReader::to_number(const YAML::Node& n, std::string_view key) const {
  if (!n.IsScalar()) fail(key, "expected a number, got " + describe(n));
  double value = 0.0;
  try {
    value = n.as<double>();
  } catch (const YAML::Exception&) {
    fail(key, "expected a number, got " + describe(n));
  }
  if (!std::isfinite(value)) fail(key, "expected a finite number, got " + describe(n));
  return value;
}

double YamlReader::number(std::string_view key) const {
  const YAML::Node n = get(key);
  if (!n.IsDefined() || n.IsNull()) fail_missing(key, "a number");
  return to_number(n, key);
}

double YamlReader::number(std::string_view key, double fallback) const {
  const YAML::Node n = get(key);
  if (!n.IsDefined() || n.IsNull()) return fallback;
  return to_number(n, key);
}

namespace {
std::string format_number(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}
}  // namespace

double YamlReader::number(std::string_view key, const Range& range) const {
  const double v = number(key);
  if (v < range.min || v > range.max) {
    fail(key, "expected " + range.what + ", got " + format_number(v));
  }
  return v;
}

double YamlReader::number(std::string_view key, double fallback, const Range& range) const {
  const double v = number(key, fallback);
  if (v < range.min || v > range.max) {
    fail(key, "expected " + range.what + ", got " + format_number(v));
  }
  return v;
}

int YamlReader::integer(std::string_view key, int fallback, int min, int max) const {
  const YAML::Node n = get(key);
  if (!n.IsDefined() || n.IsNull()) return fallback;
  const double v = to_number(n, key);
  if (v != std::floor(v) || v < min || v > max) {
    fail(key,
         "expected a whole number in " + std::to_string(min) + " .. " + std::to_string(max) + ", got " + describe(n));
  }
  return static_cast<int>(v);
}

bool YamlReader::boolean(std::string_view key, bool fallback) const {
  const YAML::Node n = get(key);
  if (!n.IsDefined() || n.IsNull()) return fallback;
  try {
    return n.as<bool>();
  } catch (const YAML::Exception&) {
    fail(key, "expected true or false, got " + describe(n));
  }
}

std::string YamlReader::string(std::string_view key) const {
  const YAML::Node n = get(key);
  if (!n.IsDefined() || n.IsNull()) fail_missing(key, "a text value");
  if (!n.IsScalar()) fail(key, "expected a text value, got " + describe(n));
  return n.Scalar();
}

std::string YamlReader::string(std::string_view key, const std::string& fallback) const {
  return has(key) ? string(key) : fallback;
}

std::string YamlReader::choice(std::string_view key, const std::vector<std::string>& choices,
                               const std::string& fallback) const {
  const std::string v = string(key, fallback);
  if (std::find(choices.begin(), choices.end(), v) != choices.end()) return v;
  std::string list;
  for (const auto& c : choices) list += (list.empty() ? "" : " | ") + c;
  std::string hint;
  if (const std::string m = closest_match(v, choices); !m.empty()) hint = " (did you mean '" + m + "'?)";
  fail(key, "expected one of " + list + ", got '" + v + "'" + hint);
}

std::vector<double> YamlReader::numbers(std::string_view key) const {
  const YAML::Node n = get(key);
  if (!n.IsDefined() || n.IsNull()) fail_missing(key, "a list of numbers");
  if (!n.IsSequence()) fail(key, "expected a list of numbers, got " + describe(n));
  std::vector<double> out;
  for (std::size_t i = 0; i < n.size(); ++i) {
    out.push_back(to_number(n[i], std::string(key) + "[" + std::to_string(i) + "]"));
  }
  return out;
}

Eigen::Vector3d YamlReader::vector3(std::string_view key) const {
  const std::vector<double> v = numbers(key);
  if (v.size() != 3) fail(key, "expected a list of 3 numbers [x, y, z], got " + std::to_string(v.size()));
  return {v[0], v[1], v[2]};
}

Eigen::Vector3d YamlReader::vector3(std::string_view key, const Eigen::Vector3d& fallback) const {
  return has(key) ? vector3(key) : fallback;
}

Eigen::Quaterniond YamlReader::to_quaternion(const YAML::Node& n, std::string_view key) const {
  if (!n.IsSequence() || n.size() != 4) fail(key, "expected a quaternion [qx, qy, qz, qw], got " + describe(n));
  double c[4];
  for (std::size_t i = 0; i < 4; ++i) c[i] = to_number(n[i], key);
  const double norm = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2] + c[3] * c[3]);
  if (norm < 1e-9) fail(key, "expected a non-zero quaternion [qx, qy, qz, qw]");
  if (std::abs(norm - 1.0) > 1e-3) {
    fail(key, "expected a unit quaternion [qx, qy, qz, qw], got norm " + format_number(norm));
  }
  return Eigen::Quaterniond(c[3], c[0], c[1], c[2]).normalized();
}

Pose YamlReader::pose(std::string_view key) const {
  Pose pose;
  const auto m = optional_map(key);
  if (!m) return pose;
  pose.position = m->vector3("position", Eigen::Vector3d::Zero());
  const YAML::Node q = m->get("orientation");
  if (q.IsDefined() && !q.IsNull()) pose.orientation = m->to_quaternion(q, "orientation");
  m->finish();
  return pose;
}

YamlReader YamlReader::map(std::string_view key) const {
  auto m = optional_map(key);
  if (!m) fail_missing(key, "a map");
  return *m;
}

std::optional<YamlReader> YamlReader::optional_map(std::string_view key) const {
  const YAML::Node n = get(key);
  if (!n.IsDefined() || n.IsNull()) return std::nullopt;
  if (!n.IsMap()) fail(key, "expected a map, got " + describe(n));
  return YamlReader(n, file_, key_path(key));
}

std::vector<YamlReader> YamlReader::sequence_of_maps(std::string_view key) const {
  auto items = optional_sequence_of_maps(key);
  if (items.empty()) fail(key, "missing or empty (expected a list of maps)");
  return items;
}

std::vector<YamlReader> YamlReader::optional_sequence_of_maps(std::string_view key) const {
  const YAML::Node n = get(key);
  std::vector<YamlReader> out;
  if (!n.IsDefined() || n.IsNull()) return out;
  if (!n.IsSequence()) fail(key, "expected a list, got " + describe(n));
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string item = std::string(key) + "[" + std::to_string(i) + "]";
    if (!n[i].IsMap()) fail(item, "expected a map, got " + describe(n[i]));
    out.emplace_back(n[i], file_, key_path(item));
  }
  return out;
}

void YamlReader::finish() const {
  std::vector<std::string> known(known_->begin(), known_->end());
  for (const auto& entry : node_) {
    const std::string key = entry.first.as<std::string>();
    if (known_->count(key)) continue;
    std::string hint;
    if (const std::string m = closest_match(key, known); !m.empty()) hint = " (did you mean '" + m + "'?)";
    fail(key, "unknown key" + hint);
  }
}

}  // namespace mcrsim
