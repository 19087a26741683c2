#pragma once
// Validation of a triangle surface: what the contact code can survive, counted so it can be reported.
#include <cstddef>
#include <string>

#include "mcrsim/contact/triangle_mesh.hpp"

namespace mcrsim {

struct MeshReport {
  std::size_t vertices = 0;                 // after merging
  std::size_t triangles = 0;                // as read
  std::size_t vertex_records = 0;           // corners as read (STL repeats every shared corner)
  std::size_t duplicate_vertices = 0;       // records merged into an earlier vertex at the same position
  std::size_t near_duplicate_vertices = 0;  // of those, merged although not bit-identical (closed cracks)
  std::size_t degenerate_triangles = 0;     // repeated corner or (near) zero area; dropped from contact
  std::size_t boundary_edges = 0;           // edges with one triangle: open ends (vessel inlets and outlets)
  std::size_t boundary_loops = 0;           // closed chains of boundary edges (one per open vessel end)
  std::size_t non_manifold_edges = 0;       // edges shared by three or more triangles
  std::size_t inconsistent_edges = 0;       // edges whose two triangles disagree on orientation
  bool closed() const { return boundary_edges == 0 && non_manifold_edges == 0; }
  std::string summary() const;  // one line for logs
};

struct MergeCounts {
  std::size_t merged = 0;  // vertices merged into an earlier one
  std::size_t near = 0;    // of those, not bit-identical to it
};

// Merges vertices closer than `merge_distance` (keeps the first), rewrites the indices.
// Unreferenced vertices are removed as well.
MergeCounts merge_duplicate_vertices(TriangleMesh& mesh, double merge_distance);

// True when the triangle has a repeated corner or its area is below `min_area`.
bool is_degenerate(const TriangleMesh& mesh, std::size_t triangle, double min_area);

// Counts degenerate triangles and edge topology. `min_area` in m^2 (0: only exact zeros).
MeshReport check_mesh(const TriangleMesh& mesh, double min_area = 0.0);

// Removes degenerate triangles in place; returns how many were removed.
std::size_t remove_degenerate_triangles(TriangleMesh& mesh, double min_area = 0.0);

}  // namespace mcrsim
