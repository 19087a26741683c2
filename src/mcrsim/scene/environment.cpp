#include "mcrsim/scene/environment.hpp"

#include "mcrsim/contact/mesh_io.hpp"

namespace mcrsim {

TriangleMesh environment_mesh(const Scene& scene, const anatomy::Anatomy* generated) {
  TriangleMesh all;
  for (const EnvironmentMesh& env : scene.environment) {
    if (!env.anatomy.empty()) {
      append_mesh(all,
                  generated && generated->name == env.anatomy ? generated->mesh : anatomy::generate(env.anatomy).mesh);
      continue;
    }
    MeshPlacement placement;
    placement.scale = env.scale;
    placement.position = env.pose.position;
    placement.orientation = env.pose.orientation;
    placement.flip_normals = env.flip_normals;
    append_mesh(all, load_mesh(env.mesh, placement).mesh);
  }
  return all;
}

}  // namespace mcrsim
