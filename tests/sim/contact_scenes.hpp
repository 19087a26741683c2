#pragma once
// Scenes built in memory for the contact tests, with meshes the tests write as ASCII STL.
#include <Eigen/Core>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#include "../temp_folder.hpp"
#include "shared_data.hpp"

namespace mcrsim::test {

struct Triangle {
  Eigen::Vector3d a, b, c;  // counter-clockwise seen from the free space
};

inline std::filesystem::path write_stl(const std::string& name, const std::vector<Triangle>& triangles) {
  const auto path = temp_file(name + ".stl");
  std::ofstream out(path);
  out.precision(17);
  out << "solid " << name << "\n";
  for (const Triangle& t : triangles) {
    const Eigen::Vector3d n = (t.b - t.a).cross(t.c - t.a).normalized();
    out << " facet normal " << n.x() << " " << n.y() << " " << n.z() << "\n  outer loop\n";
    for (const Eigen::Vector3d* v : {&t.a, &t.b, &t.c})
      out << "   vertex " << v->x() << " " << v->y() << " " << v->z() << "\n";
    out << "  endloop\n endfacet\n";
  }
  out << "endsolid " << name << "\n";
  return path;
}

// A square floor z = height, normal +z (free space above).
inline std::vector<Triangle> floor_plate(double half, double height) {
  const Eigen::Vector3d p0(-half, -half, height), p1(half, -half, height), p2(half, half, height),
      p3(-half, half, height);
  return {{p0, p1, p2}, {p0, p2, p3}};
}

// Inside wall of a torus section (tube of radius r around a circle of radius R in the x-y plane, centred at
// (0, R, 0) so that the tube's centre line starts at the origin heading +x and bends towards +y), from angle
// -extra to sweep + extra; normals point into the lumen.
inline std::vector<Triangle> torus_lumen(double R, double r, double sweep, int along, int around) {
  auto point = [&](double u, double v) {
    const Eigen::Vector3d centre(R * std::sin(u), R - R * std::cos(u), 0.0);
    const Eigen::Vector3d radial(std::sin(u), -std::cos(u), 0.0);  // from the circle's centre outwards
    return Eigen::Vector3d(centre + r * (std::cos(v) * radial + std::sin(v) * Eigen::Vector3d::UnitZ()));
  };
  std::vector<Triangle> out;
  const double start = -0.3;
  for (int i = 0; i < along; ++i) {
    const double u0 = start + (sweep - start) * i / along, u1 = start + (sweep - start) * (i + 1) / along;
    for (int j = 0; j < around; ++j) {
      const double v0 = 2 * std::numbers::pi * j / around, v1 = 2 * std::numbers::pi * (j + 1) / around;
      // winding chosen so that the normal points towards the tube's axis
      out.push_back({point(u0, v0), point(u0, v1), point(u1, v1)});
      out.push_back({point(u0, v0), point(u1, v1), point(u1, v0)});
    }
  }
  return out;
}

}  // namespace mcrsim::test

namespace mcrsim::test {

// A square wall x = position with normal -x (free space at smaller x).
inline std::vector<Triangle> wall_facing_minus_x(double position, double half) {
  const Eigen::Vector3d p0(position, -half, -half), p1(position, half, -half), p2(position, half, half),
      p3(position, -half, half);
  return {{p0, p2, p1}, {p0, p3, p2}};
}

// A square ceiling z = height, normal -z (free space below).
inline std::vector<Triangle> ceiling_plate(double half, double height) {
  const Eigen::Vector3d p0(-half, -half, height), p1(half, -half, height), p2(half, half, height),
      p3(-half, half, height);
  return {{p0, p2, p1}, {p0, p3, p2}};
}

inline std::string shared_data_dir() { return (test::shared_dir() / "data").string(); }

}  // namespace mcrsim::test
