#include "scene_source.hpp"

#include <fstream>
#include <map>
#include <mutex>
#include <sstream>

#include "mcrsim/core/error.hpp"
#include "mcrsim/core/yaml_reader.hpp"
#include "mcrsim/anatomy/dimensions.hpp"

namespace mcrsim::python {

SceneSource SceneSource::from_file(const std::filesystem::path& path) {
  // The same checks, in the same order, as load_scene: the file is read, then parsed.
  std::ifstream in(path);
  if (!in) throw InputError(path.string(), "", "cannot open the file (does it exist?)");
  std::stringstream text;
  text << in.rdbuf();
  SceneSource source{text.str(), path.string(), path.parent_path()};
  parse(source);
  return source;
}

Scene parse(const SceneSource& source) {
  return parse_scene(YamlReader::from_string(source.text, source.label), source.base_dir);
}

std::shared_ptr<const anatomy::Anatomy> shared_anatomy(const std::string& name, int variant) {
  static std::mutex mutex;
  static std::map<std::pair<std::string, int>, std::shared_ptr<const anatomy::Anatomy>> made;
  const std::lock_guard<std::mutex> lock(mutex);
  auto& a = made[{name, variant}];
  if (!a) {
    a = std::make_shared<const anatomy::Anatomy>(
        anatomy::generate(name, {}, anatomy::dimension_variant(name, static_cast<std::uint64_t>(variant))));
  }
  return a;
}

}  // namespace mcrsim::python
