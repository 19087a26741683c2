#pragma once
// Writing generated anatomies: wall meshes through assimp's exporters, centerlines as CSV.
#include <filesystem>
#include <vector>

#include "mcrsim/anatomy/centerline.hpp"
#include "mcrsim/contact/triangle_mesh.hpp"

namespace mcrsim::anatomy {

enum class MeshFormat {
  stl,  // binary STL
  obj,  // Wavefront OBJ without material file
};

// Writes `mesh` in metres, as stored. Throws InputError naming `path` when it cannot be written.
void export_mesh(const TriangleMesh& mesh, const std::filesystem::path& path, MeshFormat format);

// CSV with header `branch,name,s,x,y,z,radius` (branch: index in `centerlines`; s, x, y, z, radius in
// metres), one row per sample. Throws InputError naming `path` when it cannot be written.
void write_centerline_csv(const std::vector<Centerline>& centerlines, const std::filesystem::path& path);

}  // namespace mcrsim::anatomy
