#include "mcrsim/field/field_io.hpp"

#include <cstdio>
#include <fstream>

#include "mcrsim/core/error.hpp"
#include "mcrsim/core/numeric_csv.hpp"

namespace mcrsim {

namespace {
std::ofstream open_output(const std::string& path) {
  std::ofstream out(path);
  if (!out) throw InputError(path, "", "cannot write the file (does its folder exist?)");
  return out;
}

void put(std::string& line, double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g", v);
  line += buffer;
}
}  // namespace

std::vector<Eigen::Vector3d> read_points_csv(const std::string& path) {
  const NumericCsv table = read_numeric_csv(path, {.allow_empty_cells = true});  // unused cells may be empty
  const Eigen::Index cx = table.require("x", "point x, m"), cy = table.require("y", "point y, m"),
                     cz = table.require("z", "point z, m");
  std::vector<Eigen::Vector3d> points;
  points.reserve(static_cast<std::size_t>(table.rows()));
  for (Eigen::Index r = 0; r < table.rows(); ++r)
    points.emplace_back(table.at(r, cx), table.at(r, cy), table.at(r, cz));
  return points;
}

void write_actuation_csv(const ActuationModel& model, const std::vector<Eigen::Vector3d>& points,
                         const std::string& path) {
  std::ofstream out = open_output(path);
  const int n = model.coil_count();
  std::string line = "x,y,z";
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < n; ++j) line += ",A" + std::to_string(i) + std::to_string(j);
  for (int k = 0; k < 5; ++k)
    for (int j = 0; j < n; ++j) line += ",G" + std::to_string(k) + std::to_string(j);
  out << line << "\n";
  FieldActuation A;
  GradientActuation G;
  for (const auto& p : points) {
    actuation(model, p, A, G);
    line.clear();
    put(line, p.x());
    line += ',';
    put(line, p.y());
    line += ',';
    put(line, p.z());
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < n; ++j) {
        line += ',';
        put(line, A(i, j));
      }
    for (int k = 0; k < 5; ++k)
      for (int j = 0; j < n; ++j) {
        line += ',';
        put(line, G(k, j));
      }
    out << line << "\n";
  }
  if (!out) throw InputError(path, "", "writing the file failed");
}

void write_field_grid_csv(const std::vector<GridSample>& grid, const std::string& path) {
  std::ofstream out = open_output(path);
  out << "x,y,z,bx,by,bz\n";
  std::string line;
  for (const auto& s : grid) {
    line.clear();
    for (int k = 0; k < 3; ++k) {
      put(line, s.position[k]);
      line += ',';
    }
    for (int k = 0; k < 3; ++k) {
      put(line, s.b[k]);
      line += k < 2 ? "," : "";
    }
    out << line << "\n";
  }
  if (!out) throw InputError(path, "", "writing the file failed");
}

}  // namespace mcrsim
