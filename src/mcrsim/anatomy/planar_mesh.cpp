// The only translation unit that includes CGAL (constrained Delaunay triangulation of the floor).
#include "mcrsim/anatomy/planar_mesh.hpp"

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <cmath>
#include <algorithm>
#include <array>
#include <deque>
#include <limits>
#include <map>
#include <numbers>
#include <stdexcept>

namespace mcrsim::anatomy {
namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
struct FaceInfo {
  int nesting = -1;  // how many constraint loops separate the face from the unbounded face
};
using VertexBase = CGAL::Triangulation_vertex_base_with_info_2<int, Kernel>;
using FaceBase =
    CGAL::Constrained_triangulation_face_base_2<Kernel, CGAL::Triangulation_face_base_with_info_2<FaceInfo, Kernel>>;
using Tds = CGAL::Triangulation_data_structure_2<VertexBase, FaceBase>;
using Cdt = CGAL::Constrained_Delaunay_triangulation_2<Kernel, Tds, CGAL::Exact_predicates_tag>;
using Point = Cdt::Point;

// Flood fill across unconstrained edges, one nesting level at a time (CGAL's polygon_triangulation
// example): faces at odd nesting are inside the domain.
void mark_nesting(Cdt& cdt) {
  std::deque<std::pair<Cdt::Face_handle, int>> next_level{{cdt.infinite_face(), 0}};
  while (!next_level.empty()) {
    const auto [start, level] = next_level.front();
    next_level.pop_front();
    if (start->info().nesting != -1) continue;
    std::deque<Cdt::Face_handle> queue{start};
    start->info().nesting = level;
    while (!queue.empty()) {
      const Cdt::Face_handle f = queue.front();
      queue.pop_front();
      for (int i = 0; i < 3; ++i) {
        const Cdt::Face_handle n = f->neighbor(i);
        if (n->info().nesting != -1) continue;
        if (cdt.is_constrained({f, i})) {
          next_level.push_back({n, level + 1});
        } else {
          n->info().nesting = level;
          queue.push_back(n);
        }
      }
    }
  }
}

// Keeps the points of a closed polyline needed to stay within `tolerance` of all of them.
Loop2d simplify(const Loop2d& loop, double tolerance) {
  if (loop.size() < 8) return loop;
  Loop2d kept{loop[0]};
  std::size_t anchor = 0;
  const std::size_t n = loop.size();
  for (std::size_t j = 2; j <= n; ++j) {
    const Eigen::Vector2d& a = loop[anchor];
    const Eigen::Vector2d& b = loop[j % n];
    const Eigen::Vector2d d = b - a;
    const double len = d.norm();
    bool ok = len > 0.0;
    for (std::size_t k = anchor + 1; ok && k < j; ++k) {
      const Eigen::Vector2d e = loop[k] - a;
      ok = std::abs(d.x() * e.y() - d.y() * e.x()) / len <= tolerance;
    }
    if (!ok) {
      anchor = j - 1;
      kept.push_back(loop[anchor]);
    }
  }
  return kept;
}

double distance_to_loops(const std::vector<Loop2d>& loops, const Eigen::Vector2d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& loop : loops) {
    for (std::size_t i = 0; i < loop.size(); ++i) {
      const Eigen::Vector2d a = loop[i], d = loop[(i + 1) % loop.size()] - a;
      const double t = std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
      best = std::min(best, (p - a - t * d).norm());
    }
  }
  return best;
}

}  // namespace

Loop2d square_loop(double side, double max_edge) {
  if (!(side > 0.0 && max_edge > 0.0)) throw std::invalid_argument("square_loop: side and max_edge must be positive");
  const double h = side / 2;
  const std::array<Eigen::Vector2d, 4> corners{{{-h, -h}, {h, -h}, {h, h}, {-h, h}}};
  const int pieces = std::max(1, static_cast<int>(std::ceil(side / max_edge)));
  Loop2d loop;
  for (std::size_t c = 0; c < 4; ++c) {
    for (int k = 0; k < pieces; ++k) {
      const double t = static_cast<double>(k) / pieces;
      loop.push_back((1.0 - t) * corners[c] + t * corners[(c + 1) % 4]);
    }
  }
  return loop;
}

Loop2d circle_loop(const Eigen::Vector2d& centre, double radius, double tolerance) {
  // A chord of angle a deviates from the arc by r (1 - cos(a / 2)).
  const double a = 2.0 * std::acos(std::max(-1.0, 1.0 - tolerance / radius));
  const int n = std::max(8, static_cast<int>(std::ceil(2.0 * std::numbers::pi / a)));
  Loop2d loop;
  for (int i = 0; i < n; ++i) {
    const double t = 2.0 * std::numbers::pi * i / n;
    loop.push_back(centre + radius * Eigen::Vector2d(std::cos(t), std::sin(t)));
  }
  return loop;
}

std::vector<Loop2d> contour_loops(const Implicit& plane, const Eigen::AlignedBox2d& region, double spacing,
                                  double tolerance) {
  if (!(spacing > 0.0)) throw std::invalid_argument("contour_loops: spacing must be positive");
  // 1. Node values on a grid one cell larger than the region, so that its rim is outside.
  const Eigen::Vector2d origin = region.min() - Eigen::Vector2d::Constant(spacing);
  const auto nx = static_cast<std::size_t>(std::ceil(region.sizes().x() / spacing)) + 2;
  const auto ny = static_cast<std::size_t>(std::ceil(region.sizes().y() / spacing)) + 2;
  std::vector<double> v((nx + 1) * (ny + 1));
  const auto node = [&](std::size_t i, std::size_t j) {
    return Eigen::Vector2d(origin + spacing * Eigen::Vector2d(static_cast<double>(i), static_cast<double>(j)));
  };
  for (std::size_t j = 0; j <= ny; ++j) {
    for (std::size_t i = 0; i <= nx; ++i) {
      const Eigen::Vector2d p = node(i, j);
      double d = plane.value(Eigen::Vector3d(p.x(), p.y(), 0.0));
      if (std::abs(d) < 1e-9 * spacing) d = 1e-9 * spacing;  // no contour exactly through a node
      if (i == 0 || j == 0 || i == nx || j == ny) d = std::max(d, spacing);
      v[j * (nx + 1) + i] = d;
    }
  }
  const auto value = [&](std::size_t i, std::size_t j) { return v[j * (nx + 1) + i]; };

  // 2. Crossings keyed by grid edge; segments oriented with the inside on their left.
  const auto h_key = [&](std::size_t i, std::size_t j) { return 2 * (j * (nx + 1) + i); };
  const auto v_key = [&](std::size_t i, std::size_t j) { return 2 * (j * (nx + 1) + i) + 1; };
  std::map<std::size_t, Eigen::Vector2d> crossing;
  std::map<std::size_t, std::size_t> next;
  const auto cross = [&](std::size_t key, std::size_t i0, std::size_t j0, std::size_t i1, std::size_t j1) {
    const double a = value(i0, j0), b = value(i1, j1);
    crossing.emplace(key, node(i0, j0) + a / (a - b) * (node(i1, j1) - node(i0, j0)));
  };
  for (std::size_t j = 0; j < ny; ++j) {
    for (std::size_t i = 0; i < nx; ++i) {
      // Corners counter-clockwise and the edges that follow each of them.
      const std::array<std::pair<std::size_t, std::size_t>, 4> c{{{i, j}, {i + 1, j}, {i + 1, j + 1}, {i, j + 1}}};
      const std::array<std::size_t, 4> edge{h_key(i, j), v_key(i + 1, j), h_key(i, j + 1), v_key(i, j)};
      std::vector<std::pair<std::size_t, bool>> found;  // (edge key, leaves the inside going CCW)
      for (std::size_t e = 0; e < 4; ++e) {
        const auto [i0, j0] = c[e];
        const auto [i1, j1] = c[(e + 1) % 4];
        const bool in0 = value(i0, j0) < 0, in1 = value(i1, j1) < 0;
        if (in0 == in1) continue;
        cross(edge[e], i0, j0, i1, j1);
        found.push_back({edge[e], in0});
      }
      if (found.size() == 2) {
        const auto& exit = found[0].second ? found[0] : found[1];
        const auto& entry = found[0].second ? found[1] : found[0];
        next[exit.first] = entry.first;
      } else if (found.size() == 4) {
        // Saddle: the cell centre decides whether the inside corners connect through it.
        const double centre = (value(i, j) + value(i + 1, j) + value(i + 1, j + 1) + value(i, j + 1)) / 4;
        for (std::size_t k = 0; k < 4; ++k) {
          if (!found[k].second) continue;
          next[found[k].first] = found[centre < 0 ? (k + 1) % 4 : (k + 3) % 4].first;
        }
      }
    }
  }

  // 3. Chain the segments into loops.
  std::vector<Loop2d> loops;
  while (!next.empty()) {
    const std::size_t start = next.begin()->first;
    Loop2d loop;
    std::size_t key = start;
    do {
      loop.push_back(crossing.at(key));
      const auto it = next.find(key);
      if (it == next.end()) throw std::logic_error("contour_loops: open contour");
      key = it->second;
      next.erase(it);
    } while (key != start);
    loops.push_back(simplify(loop, tolerance));
  }
  return loops;
}

TriangleMesh extrude_domain(const std::vector<Loop2d>& loops, double z_bottom, double z_top, double interior_spacing) {
  if (loops.empty()) throw std::invalid_argument("extrude_domain: no loops");
  if (!(z_top > z_bottom)) throw std::invalid_argument("extrude_domain: z_top must exceed z_bottom");
  // 1. Constrained Delaunay triangulation of the loops.
  Cdt cdt;
  for (const auto& loop : loops) {
    if (loop.size() < 3) throw std::invalid_argument("extrude_domain: a loop needs three points");
    std::vector<Cdt::Vertex_handle> handles;
    for (const auto& p : loop) handles.push_back(cdt.insert(Point(p.x(), p.y())));
    for (std::size_t i = 0; i < handles.size(); ++i)
      cdt.insert_constraint(handles[i], handles[(i + 1) % handles.size()]);
  }
  const std::size_t boundary_vertices = cdt.number_of_vertices();
  std::size_t loop_points = 0;
  for (const auto& loop : loops) loop_points += loop.size();
  if (boundary_vertices != loop_points) throw std::invalid_argument("extrude_domain: loops cross or share points");
  mark_nesting(cdt);

  // 2. Interior vertices on a grid, where the nearest loop vertex is at least a grid step away.
  if (interior_spacing > 0.0) {
    Eigen::AlignedBox2d box;
    for (const auto& loop : loops) {
      for (const auto& p : loop) box.extend(p);
    }
    std::vector<Point> extra;
    for (double x = box.min().x() + interior_spacing; x < box.max().x(); x += interior_spacing) {
      for (double y = box.min().y() + interior_spacing; y < box.max().y(); y += interior_spacing) {
        const Point p(x, y);
        const Cdt::Face_handle f = cdt.locate(p);
        if (cdt.is_infinite(f) || f->info().nesting % 2 != 1) continue;
        if (distance_to_loops(loops, Eigen::Vector2d(x, y)) < interior_spacing) continue;
        extra.push_back(p);
      }
    }
    for (const auto& p : extra) cdt.insert(p);
    for (auto f = cdt.all_faces_begin(); f != cdt.all_faces_end(); ++f) f->info().nesting = -1;
    mark_nesting(cdt);
  }

  // 3. Floor and lid share each vertex index pair (bottom 2k, top 2k + 1).
  TriangleMesh mesh;
  int index = 0;
  for (auto v = cdt.finite_vertices_begin(); v != cdt.finite_vertices_end(); ++v) {
    v->info() = index++;
    mesh.vertices.emplace_back(v->point().x(), v->point().y(), z_bottom);
    mesh.vertices.emplace_back(v->point().x(), v->point().y(), z_top);
  }
  const auto bottom = [](Cdt::Vertex_handle v) { return 2 * v->info(); };
  const auto top = [](Cdt::Vertex_handle v) { return 2 * v->info() + 1; };
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f) {
    if (f->info().nesting % 2 != 1) continue;
    const auto a = f->vertex(0), b = f->vertex(1), c = f->vertex(2);  // counter-clockwise from above
    mesh.triangles.emplace_back(bottom(a), bottom(b), bottom(c));     // floor faces up
    mesh.triangles.emplace_back(top(a), top(c), top(b));              // lid faces down
    // 4. A wall under each constrained edge of the domain; the domain lies left of a -> b.
    for (int i = 0; i < 3; ++i) {
      if (!cdt.is_constrained({f, i})) continue;
      const auto p = f->vertex(Cdt::ccw(i)), q = f->vertex(Cdt::cw(i));
      mesh.triangles.emplace_back(bottom(p), top(p), top(q));
      mesh.triangles.emplace_back(bottom(p), top(q), bottom(q));
    }
  }
  return mesh;
}

}  // namespace mcrsim::anatomy
