#pragma once
// Meshes generated in the tests, with known geometry, and writers for the file formats.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <map>
#include <utility>
#include <vector>
#include <numbers>
#include <random>
#include <string>

#include "mcrsim/contact/triangle_mesh.hpp"
#include "shared_data.hpp"

namespace mcrsim::test {

// Axis-aligned box [lower, upper]; normals outward (inward when `inward`).
inline TriangleMesh make_box(const Eigen::Vector3d& lower, const Eigen::Vector3d& upper, bool inward = false) {
  TriangleMesh m;
  for (int i = 0; i < 8; ++i)
    m.vertices.emplace_back((i & 1) ? upper.x() : lower.x(), (i & 2) ? upper.y() : lower.y(),
                            (i & 4) ? upper.z() : lower.z());
  // Each face as a quad, counter-clockwise seen from outside.
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    m.triangles.emplace_back(q[0], q[1], q[2]);
    m.triangles.emplace_back(q[0], q[2], q[3]);
  }
  if (inward)
    for (auto& t : m.triangles) std::swap(t[1], t[2]);
  return m;
}

// Square [-half, half]^2 in the plane z = 0, n x n quads, normals +z.
inline TriangleMesh make_plane(double half, int n) {
  TriangleMesh m;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) m.vertices.emplace_back(-half + 2.0 * half * i / n, -half + 2.0 * half * j / n, 0.0);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = j * (n + 1) + i, b = a + 1, c = a + n + 2, d = a + n + 1;
      m.triangles.emplace_back(a, b, c);
      m.triangles.emplace_back(a, c, d);
    }
  return m;
}

// Open tube (prism) of circumradius R along z in [0, length], `sides` flat faces, `rings` bands;
// normals point into the lumen.
inline TriangleMesh make_tube(double radius, double length, int sides, int rings) {
  TriangleMesh m;
  for (int j = 0; j <= rings; ++j)
    for (int i = 0; i < sides; ++i) {
      const double a = 2.0 * std::numbers::pi * i / sides;
      m.vertices.emplace_back(radius * std::cos(a), radius * std::sin(a), length * j / rings);
    }
  for (int j = 0; j < rings; ++j)
    for (int i = 0; i < sides; ++i) {
      const int a = j * sides + i, b = j * sides + (i + 1) % sides, c = b + sides, d = a + sides;
      // Counter-clockwise seen from the axis.
      m.triangles.emplace_back(a, c, b);
      m.triangles.emplace_back(a, d, c);
    }
  return m;
}

// Icosphere of radius R (vertices on the sphere), normals outward.
inline TriangleMesh make_sphere(const Eigen::Vector3d& center, double radius, int subdivisions) {
  TriangleMesh m;
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  const double v[12][3] = {{-1, t, 0},  {1, t, 0},  {-1, -t, 0}, {1, -t, 0}, {0, -1, t},  {0, 1, t},
                           {0, -1, -t}, {0, 1, -t}, {t, 0, -1},  {t, 0, 1},  {-t, 0, -1}, {-t, 0, 1}};
  for (const auto& p : v) m.vertices.push_back(Eigen::Vector3d(p[0], p[1], p[2]).normalized());
  const int f[20][3] = {{0, 11, 5},  {0, 5, 1},  {0, 1, 7},  {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                        {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
                        {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (const auto& tri : f) m.triangles.emplace_back(tri[0], tri[1], tri[2]);
  for (int s = 0; s < subdivisions; ++s) {
    std::vector<Eigen::Vector3i> next;
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      m.vertices.push_back(
          (m.vertices[static_cast<std::size_t>(a)] + m.vertices[static_cast<std::size_t>(b)]).normalized());
      const int id = static_cast<int>(m.vertices.size()) - 1;
      mid[key] = id;
      return id;
    };
    for (const auto& tri : m.triangles) {
      const int a = midpoint(tri[0], tri[1]), b = midpoint(tri[1], tri[2]), c = midpoint(tri[2], tri[0]);
      next.emplace_back(tri[0], a, c);
      next.emplace_back(tri[1], b, a);
      next.emplace_back(tri[2], c, b);
      next.emplace_back(a, b, c);
    }
    m.triangles = std::move(next);
  }
  for (auto& p : m.vertices) p = center + radius * p;
  return m;
}

inline void write_binary_stl(const std::filesystem::path& file, const TriangleMesh& m) {
  std::ofstream out(file, std::ios::binary);
  char header[80] = "binary stl written by the mcrsim tests";
  out.write(header, 80);
  const auto n = static_cast<std::uint32_t>(m.triangles.size());
  out.write(reinterpret_cast<const char*>(&n), 4);
  for (const auto& t : m.triangles) {
    const Eigen::Vector3d a = m.vertices[static_cast<std::size_t>(t[0])],
                          b = m.vertices[static_cast<std::size_t>(t[1])],
                          c = m.vertices[static_cast<std::size_t>(t[2])];
    const Eigen::Vector3d nrm = (b - a).cross(c - a).normalized();
    float values[12];
    for (int k = 0; k < 3; ++k) {
      values[k] = static_cast<float>(nrm[k]);
      values[3 + k] = static_cast<float>(a[k]);
      values[6 + k] = static_cast<float>(b[k]);
      values[9 + k] = static_cast<float>(c[k]);
    }
    out.write(reinterpret_cast<const char*>(values), sizeof(values));
    const std::uint16_t attribute = 0;
    out.write(reinterpret_cast<const char*>(&attribute), 2);
  }
}

inline void write_ascii_stl(const std::filesystem::path& file, const TriangleMesh& m) {
  std::ofstream out(file);
  out.precision(17);
  out << "solid test\n";
  for (const auto& t : m.triangles) {
    out << "  facet normal 0 0 0\n    outer loop\n";
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d& v = m.vertices[static_cast<std::size_t>(t[k])];
      out << "      vertex " << v.x() << " " << v.y() << " " << v.z() << "\n";
    }
    out << "    endloop\n  endfacet\n";
  }
  out << "endsolid test\n";
}

inline void write_obj(const std::filesystem::path& file, const TriangleMesh& m) {
  std::ofstream out(file);
  out.precision(17);
  for (const auto& v : m.vertices) out << "v " << v.x() << " " << v.y() << " " << v.z() << "\n";
  for (const auto& t : m.triangles) out << "f " << t[0] + 1 << " " << t[1] + 1 << " " << t[2] + 1 << "\n";
}

// A fresh directory under the system temp dir, removed with the object.
class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    path_ = std::filesystem::temp_directory_path() / ("mcrsim_contact_" + std::to_string(rd()) + std::to_string(rd()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

inline std::filesystem::path shared_mesh(const std::string& name) {
  return test::shared_dir() / "data" / "meshes" / name;
}

// Signed volume (divergence theorem): positive when the normals point out of the enclosed region.
inline double signed_volume(const TriangleMesh& m) {
  double v = 0.0;
  for (const auto& t : m.triangles)
    v += m.vertices[static_cast<std::size_t>(t[0])].dot(
             m.vertices[static_cast<std::size_t>(t[1])].cross(m.vertices[static_cast<std::size_t>(t[2])])) /
         6.0;
  return v;
}

}  // namespace mcrsim::test
