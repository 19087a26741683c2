#pragma once
// The scene's environment as one triangle mesh in metres: its meshes read, scaled, posed and flipped, and its
// generated anatomies, merged. Shared by the contact model and the top-view renderer.
#include <memory>

#include "mcrsim/anatomy/anatomy.hpp"
#include "mcrsim/contact/collision_mesh.hpp"
#include "mcrsim/contact/wall_field.hpp"
#include "mcrsim/contact/triangle_mesh.hpp"
#include "mcrsim/scene/scene.hpp"

namespace mcrsim {

// `generated` (optional) is an anatomy already generated for the scene; it is reused instead of generated again.
TriangleMesh environment_mesh(const Scene& scene, const anatomy::Anatomy* generated = nullptr);

// A loaded mesh's walls as a field (contact.walls: distance_field): the voxels of `voxel` within `band` of its walls
// keep its nearest triangle, and are left out beyond its open ends (a closest point on an open edge is no wall: a
// probe there sees none). The field shares the mesh: its samples are resolved on the mesh's triangles (the nearest
// of the eight voxels' nearest triangles, normals into the free space), so that it is the mesh's own signed distance
// wherever the voxels hold its nearest triangle.
std::shared_ptr<const WallField> mesh_wall_field(std::shared_ptr<const CollisionMesh> mesh, double voxel, double band);
// Its voxel for a rod of this smallest radius: the radius, within 0.25 to 1 mm, m.
double mesh_field_voxel(double radius);
// About how many voxels mesh_wall_field samples: the walls' area times the sampled band's width, over a voxel's volume.
double mesh_field_voxels(const CollisionMesh& mesh, double voxel, double band);

}  // namespace mcrsim
