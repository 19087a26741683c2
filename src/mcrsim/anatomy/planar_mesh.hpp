#pragma once
// Planar phantoms are 2D domains extruded between a floor and a lid. Meshing them directly keeps the
// side walls exactly vertical and the floor and lid flat with few, large triangles, which a volume
// mesher cannot do for a plate 50 times wider than high.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "mcrsim/anatomy/implicit.hpp"
#include "mcrsim/contact/triangle_mesh.hpp"

namespace mcrsim::anatomy {

using Loop2d = std::vector<Eigen::Vector2d>;  // a closed polyline, last point not repeated

// The counter-clockwise square of side `side` centred on the origin, its sides split into pieces no
// longer than `max_edge` (so that floor and lid triangles along it stay small).
Loop2d square_loop(double side, double max_edge);
// A circle as a polygon with its vertices on the circle and chords within `tolerance` of the arc.
Loop2d circle_loop(const Eigen::Vector2d& centre, double radius, double tolerance);

// The boundary of {value(x, y, 0) < 0} inside `region`, by marching squares with spacing `spacing`,
// simplified so that no dropped sample is farther than `tolerance` from the kept polyline.
std::vector<Loop2d> contour_loops(const Implicit& plane, const Eigen::AlignedBox2d& region, double spacing,
                                  double tolerance);

// The closed surface of the free space bounded by `loops` (non-crossing; nesting decides what is inside:
// the region inside an odd number of loops) between z_bottom and z_top: floor, lid and side walls, normals
// into the free space. Floor and lid get extra vertices on a grid of `interior_spacing` where they are at
// least that far from the walls, so that no triangle spans the whole plate. Throws std::invalid_argument
// on intersecting or empty loops.
TriangleMesh extrude_domain(const std::vector<Loop2d>& loops, double z_bottom, double z_top, double interior_spacing);

}  // namespace mcrsim::anatomy
