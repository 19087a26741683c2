#pragma once
// Turns an implicit free space into a closed triangle mesh of its wall, normals into the free space.
#include "mcrsim/anatomy/implicit.hpp"
#include "mcrsim/contact/triangle_mesh.hpp"

namespace mcrsim::anatomy {

struct PolygoniseOptions {
  // m; the wall lies within about 0.1 voxel of the true surface (chords cut inside curved walls). Smaller
  // voxels give proportionally more triangles: about 2 per voxel face of the wall.
  double voxel_size = 1e-3;
};

// Samples `shape` on a narrow band of voxels and extracts its zero level set (OpenVDB's volumeToMesh).
// The result is closed and manifold, triangles wound counter-clockwise seen from the free space.
// Throws std::invalid_argument for a non-positive voxel size or an empty shape.
TriangleMesh polygonise(const Implicit& shape, const PolygoniseOptions& options);

}  // namespace mcrsim::anatomy
