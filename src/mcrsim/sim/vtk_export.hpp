#pragma once
// A run's recorded shapes (shapes.csv) and an anatomy mesh as VTK XML PolyData (.vtp) files with a .pvd
// collection, for ParaView. The format is ASCII XML (VTK File Formats, "XML File Formats": PolyData with
// Points, Lines/Polys as connectivity + offsets, and PointData arrays).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "mcrsim/contact/triangle_mesh.hpp"

namespace mcrsim {

// The instrument's nodes at one recorded step, proximal to distal.
struct ShapeFrame {
  long step = 0;
  double time = 0.0;                            // s
  std::vector<Eigen::Vector3d> position;        // m
  std::vector<Eigen::Quaterniond> orientation;  // node frames; the tangent is the local x axis
};

// Reads shapes.csv (step,t,node,x,y,z,qx,qy,qz,qw), grouped by step in file order. Errors name the file and
// the line: missing columns, nodes out of order within a step.
std::vector<ShapeFrame> read_shapes_csv(const std::filesystem::path& file);

// One polyline through the nodes; point data: node index along the arc ("arc_length_index"), arc length
// from the proximal node ("arc_length", m), unit tangent ("tangent") and node frame ("orientation", xyzw).
void write_shape_vtp(const std::filesystem::path& file, const ShapeFrame& frame);

// A triangle surface as polygons (no point data).
void write_mesh_vtp(const std::filesystem::path& file, const TriangleMesh& mesh);

// Points as vertices with one vector per point (name `vectors`) and its magnitude (`vectors`_magnitude), e.g. a
// field sampled on a grid for ParaView's glyphs.
void write_point_vectors_vtp(const std::filesystem::path& file, const std::vector<Eigen::Vector3d>& points,
                             const std::vector<Eigen::Vector3d>& vectors, const std::string& name);

// A ParaView collection: one <DataSet timestep=... file=...> per entry; file names relative to the .pvd.
struct CollectionEntry {
  double time = 0.0;
  std::string file;
};
void write_pvd(const std::filesystem::path& file, const std::vector<CollectionEntry>& entries);

struct VtkExport {
  std::size_t frames = 0;
  std::filesystem::path collection;           // out/shapes.pvd
  std::optional<std::filesystem::path> mesh;  // out/anatomy.vtp
};

// Writes out/shapes/shape_<step>.vtp for every recorded step, out/shapes.pvd, and out/anatomy.vtp when a
// mesh is given.
VtkExport export_run_vtk(const std::filesystem::path& run_dir, const std::filesystem::path& out,
                         const std::optional<TriangleMesh>& mesh = std::nullopt);

}  // namespace mcrsim
