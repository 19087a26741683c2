#include "mcrsim/field/emns_factory.hpp"

#include "mcrsim/field/uniform_field.hpp"

namespace mcrsim {

std::unique_ptr<Emns> make_emns(const YamlReader& emns, const std::filesystem::path& /*scene_dir*/) {
  const std::string type = emns.choice("type", {"uniform"}, "uniform");
  return std::make_unique<UniformField>();
}

}  // namespace mcrsim
