#pragma once
// Meshes that cannot silently fail: each mesh file of a scene is checked against the instrument on load.
//   - scale: a mesh larger than a body (a file in millimetres read as metres) or smaller than the instrument's
//     diameter is an error naming environment[i].scale;
//   - pose: an entry far outside the environment's bounding box is an error naming instrument.base (or the
//     mesh's pose);
//   - flip_normals: the entry and the first millimetres of the insertion line must lie on the free-space side
//     of every mesh (positive signed distance). Where they lie behind a mesh's walls, the winding number's
//     magnitude (blind to the winding) tells why: enclosed by the mesh's surface, its normals point out of the
//     lumen, an error naming environment[i].flip_normals; outside it, the entry is in the wall, an error naming
//     the pose.
// The open boundaries of every mesh (vessel inlets and outlets) are reported, not rejected.
#include <string>
#include <vector>

#include "mcrsim/anatomy/anatomy.hpp"
#include "mcrsim/contact/mesh_check.hpp"
#include "mcrsim/contact/triangle_mesh.hpp"
#include "mcrsim/scene/scene.hpp"

namespace mcrsim {

// What was found in one environment entry.
struct EnvironmentMeshReport {
  std::string source;  // mesh file, or "anatomy NAME"
  MeshReport mesh;
  double entry_signed_distance = 0.0;  // m, of the entry from this mesh (> 0: free space)
};

struct CheckedEnvironment {
  TriangleMesh mesh;  // every entry merged, as environment_mesh() builds it
  std::vector<EnvironmentMeshReport> reports;
};

// Loads the scene's environment (as environment_mesh()) and checks every mesh file against the instrument's
// entry pose `entry`, its inserted length and outer radius. Throws InputError naming the scene file and key.
CheckedEnvironment checked_environment_mesh(const Scene& scene, const Pose& entry, double inserted_length,
                                            double outer_radius, const anatomy::Anatomy* generated = nullptr);

// The generalised winding number of `mesh` about p: +-1 inside a closed surface (+1 when its normals point
// outward, -1 when they point inward, towards p), 0 outside it; an open surface gives values in between, near
// +-1 inside a vessel whose open ends are small. Its magnitude does not depend on the triangles' winding.
double winding_number(const TriangleMesh& mesh, const Eigen::Vector3d& p);

}  // namespace mcrsim
