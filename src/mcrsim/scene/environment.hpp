#pragma once
// The scene's environment as one triangle mesh in metres: its meshes read, scaled, posed and flipped, and its
// generated anatomies, merged. Shared by the contact model and the top-view renderer.
#include "mcrsim/anatomy/anatomy.hpp"
#include "mcrsim/contact/triangle_mesh.hpp"
#include "mcrsim/scene/scene.hpp"

namespace mcrsim {

// `generated` (optional) is an anatomy already generated for the scene; it is reused instead of generated again.
TriangleMesh environment_mesh(const Scene& scene, const anatomy::Anatomy* generated = nullptr);

}  // namespace mcrsim
