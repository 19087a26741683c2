#include "mcrsim/sim/vtk_export.hpp"

#include <fmt/format.h>

#include <cmath>
#include <fstream>

#include "mcrsim/core/numeric_csv.hpp"
#include "mcrsim/core/error.hpp"

namespace mcrsim {

namespace {

std::ofstream open(const std::filesystem::path& path) {
  std::ofstream out(path);
  if (!out) throw InputError(path.string(), "", "cannot write the file (is the output folder writable?)");
  return out;
}

void close(std::ofstream& out, const std::filesystem::path& path) {
  out.close();
  if (!out) throw InputError(path.string(), "", "cannot write the file (disk full?)");
}

// Shortest text that reads back as the same double.
std::string number(double v) { return fmt::format("{}", v); }

void write_vectors(std::ofstream& out, const std::string& attributes, const std::vector<Eigen::Vector3d>& v) {
  out << "        <DataArray type=\"Float64\"" << attributes << " NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (const Eigen::Vector3d& p : v)
    out << "          " << number(p.x()) << " " << number(p.y()) << " " << number(p.z()) << "\n";
  out << "        </DataArray>\n";
}

void write_indices(std::ofstream& out, const std::string& name, const std::vector<long>& values) {
  out << "        <DataArray type=\"Int64\" Name=\"" << name << "\" format=\"ascii\">\n          ";
  for (std::size_t i = 0; i < values.size(); ++i) out << (i == 0 ? "" : " ") << values[i];
  out << "\n        </DataArray>\n";
}

const char* kHeader =
    "<?xml version=\"1.0\"?>\n"
    "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
    "  <PolyData>\n";
const char* kFooter = "  </PolyData>\n</VTKFile>\n";

}  // namespace

std::vector<ShapeFrame> read_shapes_csv(const std::filesystem::path& file) {
  const NumericCsv csv = read_numeric_csv(file);
  const char* what = "shapes.csv columns step,t,node,x,y,z,qx,qy,qz,qw";
  const Eigen::Index c_step = csv.require("step", what), c_t = csv.require("t", what),
                     c_node = csv.require("node", what);
  const Eigen::Index cx = csv.require("x", what), cy = csv.require("y", what), cz = csv.require("z", what);
  const Eigen::Index qx = csv.require("qx", what), qy = csv.require("qy", what), qz = csv.require("qz", what),
                     qw = csv.require("qw", what);
  std::vector<ShapeFrame> frames;
  for (Eigen::Index r = 0; r < csv.values.rows(); ++r) {
    const auto step = static_cast<long>(std::lround(csv.values(r, c_step)));
    const auto node = static_cast<long>(std::lround(csv.values(r, c_node)));
    if (frames.empty() || frames.back().step != step) {
      frames.push_back({step, csv.values(r, c_t), {}, {}});
    }
    ShapeFrame& f = frames.back();
    if (node != static_cast<long>(f.position.size())) {
      throw InputError(file.string(),
                       "line " + std::to_string(csv.lines[static_cast<std::size_t>(r)]) + ", column node",
                       "expected node " + std::to_string(f.position.size()) + " of step " + std::to_string(step) +
                           " (nodes in order from 0)");
    }
    f.position.emplace_back(csv.values(r, cx), csv.values(r, cy), csv.values(r, cz));
    f.orientation.emplace_back(
        Eigen::Quaterniond(csv.values(r, qw), csv.values(r, qx), csv.values(r, qy), csv.values(r, qz)).normalized());
  }
  if (frames.empty()) throw InputError(file.string(), "", "expected at least one recorded shape");
  return frames;
}

void write_shape_vtp(const std::filesystem::path& file, const ShapeFrame& frame) {
  const std::size_t n = frame.position.size();
  std::vector<long> index(n);
  std::vector<Eigen::Vector3d> tangent(n);
  for (std::size_t i = 0; i < n; ++i) {
    index[i] = static_cast<long>(i);
    tangent[i] = frame.orientation[i] * Eigen::Vector3d::UnitX();
  }
  std::ofstream out = open(file);
  out << kHeader;
  out << "    <Piece NumberOfPoints=\"" << n << "\" NumberOfVerts=\"0\" NumberOfLines=\"1\" NumberOfStrips=\"0\""
      << " NumberOfPolys=\"0\">\n";
  out << "      <PointData Scalars=\"arc_length\" Vectors=\"tangent\">\n";
  write_indices(out, "arc_length_index", index);
  out << "        <DataArray type=\"Float64\" Name=\"arc_length\" format=\"ascii\">\n          ";
  double s = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (i > 0) s += (frame.position[i] - frame.position[i - 1]).norm();
    out << (i == 0 ? "" : " ") << number(s);
  }
  out << "\n        </DataArray>\n";
  write_vectors(out, " Name=\"tangent\"", tangent);
  out << "        <DataArray type=\"Float64\" Name=\"orientation\" NumberOfComponents=\"4\" format=\"ascii\">\n";
  for (const Eigen::Quaterniond& q : frame.orientation) {
    out << "          " << number(q.x()) << " " << number(q.y()) << " " << number(q.z()) << " " << number(q.w())
        << "\n";
  }
  out << "        </DataArray>\n      </PointData>\n      <Points>\n";
  write_vectors(out, "", frame.position);
  out << "      </Points>\n      <Lines>\n";
  write_indices(out, "connectivity", index);
  write_indices(out, "offsets", {static_cast<long>(n)});
  out << "      </Lines>\n    </Piece>\n" << kFooter;
  close(out, file);
}

void write_mesh_vtp(const std::filesystem::path& file, const TriangleMesh& mesh) {
  std::vector<long> connectivity, offsets;
  connectivity.reserve(3 * mesh.triangles.size());
  for (const Eigen::Vector3i& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) connectivity.push_back(t[k]);
    offsets.push_back(static_cast<long>(connectivity.size()));
  }
  std::ofstream out = open(file);
  out << kHeader;
  out << "    <Piece NumberOfPoints=\"" << mesh.vertices.size() << "\" NumberOfVerts=\"0\" NumberOfLines=\"0\""
      << " NumberOfStrips=\"0\" NumberOfPolys=\"" << mesh.triangles.size() << "\">\n      <Points>\n";
  write_vectors(out, "", mesh.vertices);
  out << "      </Points>\n      <Polys>\n";
  write_indices(out, "connectivity", connectivity);
  write_indices(out, "offsets", offsets);
  out << "      </Polys>\n    </Piece>\n" << kFooter;
  close(out, file);
}

void write_point_vectors_vtp(const std::filesystem::path& file, const std::vector<Eigen::Vector3d>& points,
                             const std::vector<Eigen::Vector3d>& vectors, const std::string& name) {
  std::vector<long> connectivity(points.size()), offsets(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    connectivity[i] = static_cast<long>(i);
    offsets[i] = static_cast<long>(i + 1);
  }
  std::ofstream out = open(file);
  out << kHeader;
  out << "    <Piece NumberOfPoints=\"" << points.size() << "\" NumberOfVerts=\"" << points.size()
      << "\" NumberOfLines=\"0\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n";
  out << "      <PointData Scalars=\"" << name << "_magnitude\" Vectors=\"" << name << "\">\n";
  write_vectors(out, " Name=\"" + name + "\"", vectors);
  out << "        <DataArray type=\"Float64\" Name=\"" << name << "_magnitude\" format=\"ascii\">\n          ";
  for (std::size_t i = 0; i < vectors.size(); ++i) out << (i == 0 ? "" : " ") << number(vectors[i].norm());
  out << "\n        </DataArray>\n      </PointData>\n      <Points>\n";
  write_vectors(out, "", points);
  out << "      </Points>\n      <Verts>\n";
  write_indices(out, "connectivity", connectivity);
  write_indices(out, "offsets", offsets);
  out << "      </Verts>\n    </Piece>\n" << kFooter;
  close(out, file);
}

void write_pvd(const std::filesystem::path& file, const std::vector<CollectionEntry>& entries) {
  std::ofstream out = open(file);
  out << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
         "  <Collection>\n";
  for (const CollectionEntry& e : entries) {
    out << "    <DataSet timestep=\"" << number(e.time) << "\" group=\"\" part=\"0\" file=\"" << e.file << "\"/>\n";
  }
  out << "  </Collection>\n</VTKFile>\n";
  close(out, file);
}

VtkExport export_run_vtk(const std::filesystem::path& run_dir, const std::filesystem::path& out,
                         const std::optional<TriangleMesh>& mesh) {
  const std::vector<ShapeFrame> frames = read_shapes_csv(run_dir / "shapes.csv");
  std::error_code ec;
  std::filesystem::create_directories(out / "shapes", ec);
  if (ec) throw InputError(out.string(), "", "cannot create the output folder: " + ec.message());
  VtkExport result;
  std::vector<CollectionEntry> entries;
  for (const ShapeFrame& f : frames) {
    const std::string name = fmt::format("shapes/shape_{:06d}.vtp", f.step);
    write_shape_vtp(out / name, f);
    entries.push_back({f.time, name});
  }
  result.frames = frames.size();
  result.collection = out / "shapes.pvd";
  write_pvd(result.collection, entries);
  if (mesh) {
    result.mesh = out / "anatomy.vtp";
    write_mesh_vtp(*result.mesh, *mesh);
  }
  return result;
}

}  // namespace mcrsim
