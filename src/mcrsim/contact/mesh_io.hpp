#pragma once
// Environment meshes from files: STL (binary and ASCII) and OBJ, placed in the scene frame in metres.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <filesystem>
#include <vector>

#include "mcrsim/contact/mesh_check.hpp"
#include "mcrsim/contact/triangle_mesh.hpp"

namespace mcrsim {

// How a mesh file is put into the scene: p_scene = R(orientation) * (scale * p_file) + position.
// Scale comes first so that `position` is in metres whatever unit the file uses.
struct MeshPlacement {
  double scale = 1.0;                                               // file unit -> m (0.001 for mm)
  Eigen::Vector3d position = Eigen::Vector3d::Zero();               // m
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // normalised on use
  bool flip_normals = false;  // reverse the winding so normals point into the free space
  // Vertices closer than this (in metres, after scaling) are one vertex. STL stores each
  // triangle's corners separately, so without merging no triangle would know its neighbours.
  double merge_distance = 1e-9;
};

// Builds a placement from a pose written as [x,y,z] and [qx,qy,qz,qw].
MeshPlacement make_placement(double scale, const Eigen::Vector3d& position, const Eigen::Vector4d& quaternion_xyzw,
                             bool flip_normals);

struct LoadedMesh {
  TriangleMesh mesh;  // placed, merged, degenerate triangles removed
  MeshReport report;  // what was found in the file (before degenerate triangles were dropped)
};

// Reads an STL or OBJ file. Throws InputError naming the file when it cannot be read, is empty,
// holds a non-finite coordinate, or the placement is invalid. Degenerate triangles, duplicate
// vertices, open boundaries and non-manifold edges are reported, not rejected.
LoadedMesh load_mesh(const std::filesystem::path& file, const MeshPlacement& placement = {});

// Applies a placement to a mesh already in memory (generated meshes use the same path as files).
// `source` names the mesh in error messages.
LoadedMesh place_mesh(const TriangleMesh& mesh_in_file_units, const MeshPlacement& placement,
                      const std::string& source);

// Appends `part` to `scene` (several meshes per scene become one collision surface).
void append_mesh(TriangleMesh& scene, const TriangleMesh& part);

}  // namespace mcrsim
