#pragma once
// Turns an implicit free space into a closed triangle mesh of its wall, normals into the free space.
#include <Eigen/Geometry>
#include <functional>
#include <memory>
#include <span>

#include "mcrsim/anatomy/implicit.hpp"
#include "mcrsim/contact/triangle_mesh.hpp"
#include "mcrsim/contact/wall_field.hpp"

namespace mcrsim::anatomy {

struct PolygoniseOptions {
  // m; the wall lies within about 0.1 voxel of the true surface (chords cut inside curved walls). Smaller
  // voxels give proportionally more triangles: about 2 per voxel face of the wall.
  double voxel_size = 1e-3;
  // m; > 0: the sampled values are also kept as a WallField on a band at least this wide on each side of the wall.
  double field_band = 0.0;
};

struct PolygonisedWall {
  TriangleMesh mesh;
  std::shared_ptr<const WallField> field;  // when PolygoniseOptions::field_band > 0
};

// Samples `shape` on a narrow band of voxels and extracts its zero level set (OpenVDB's volumeToMesh).
// The result is closed and manifold, triangles wound counter-clockwise seen from the free space.
// Throws std::invalid_argument for a non-positive voxel size or an empty shape.
TriangleMesh polygonise(const Implicit& shape, const PolygoniseOptions& options);
// The same, with the sampled signed distance as a WallField (trilinear within each voxel; the band widened to
// options.field_band plus a voxel). The mesh is the one polygonise() returns.
PolygonisedWall polygonise_wall(const Implicit& shape, const PolygoniseOptions& options);

// A signed distance to walls at p (negative in the free space, as WallField's), and in `tag` what it was measured to
// (a mesh's nearest triangle). It may return infinity for a point farther than `limit` from every wall, and NaN
// where a point has no distance to a wall (beyond an open end of a mesh). Called from several threads at once.
using TaggedDistance = std::function<double(const Eigen::Vector3d& p, double limit, int& tag)>;
// A sample at p from the tags of the (up to eight, distinct) voxels around it: the value and gradient of a
// WallField, false for no wall.
using ResolveSample =
    std::function<bool(const Eigen::Vector3d& p, std::span<const int> tags, double& value, Eigen::Vector3d& gradient)>;

// Such a distance sampled the same way, on the voxels of size `voxel` within `band` (plus a voxel) of a wall inside
// `bounds` (widened by the band), each voxel keeping its tag: a loaded mesh's walls as a field, whose samples are
// resolved from the tags around them. Voxels of NaN are left out: a probe there sees no wall. Throws
// std::invalid_argument for a non-positive voxel or band, empty bounds, or no wall within them.
std::shared_ptr<const WallField> sample_wall_field(const TaggedDistance& distance, ResolveSample resolve,
                                                   const Eigen::AlignedBox3d& bounds, double voxel, double band);

}  // namespace mcrsim::anatomy
