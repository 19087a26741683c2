#include "mcrsim/contact/swept_check.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include "mcrsim/core/kernel.hpp"

namespace mcrsim {
namespace {

// Closest points between segments p0-p1 and q0-q1 (Ericson 5.1.9); returns the squared distance.
double segment_segment(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& q0,
                       const Eigen::Vector3d& q1, double& s, double& t) {
  const Eigen::Vector3d d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  const double tiny = 1e-300;
  if (a <= tiny && e <= tiny) {
    s = t = 0.0;
  } else if (a <= tiny) {
    s = 0.0;
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= tiny) {
      t = 0.0;
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      s = denom > 0.0 ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0.0) {
        t = 0.0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1.0) {
        t = 1.0;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  return (p0 + s * d1 - (q0 + t * d2)).squaredNorm();
}

// Real roots in [0, 1] of c2 t^2 + c1 t + c0, ascending.
int roots_in_unit_interval(double c2, double c1, double c0, double scale, std::array<double, 2>& roots) {
  int n = 0;
  auto keep = [&](double t) {
    if (t >= 0.0 && t <= 1.0) roots[static_cast<std::size_t>(n++)] = t;
  };
  const double eps = 1e-14 * scale;
  if (std::abs(c2) <= eps) {
    if (std::abs(c1) > eps) keep(-c0 / c1);
  } else {
    const double disc = c1 * c1 - 4.0 * c2 * c0;
    if (disc >= 0.0) {
      // Numerically stable pair of roots.
      const double q = -0.5 * (c1 + std::copysign(std::sqrt(disc), c1));
      const double r1 = q / c2;
      const double r2 = q != 0.0 ? c0 / q : r1;
      keep(std::min(r1, r2));
      if (r2 != r1) keep(std::max(r1, r2));
    }
  }
  return n;
}

}  // namespace

double segment_triangle_intersection(const Eigen::Vector3d& p, const Eigen::Vector3d& q, const Eigen::Vector3d& a,
                                     const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, qp = p - q;
  const Eigen::Vector3d n = ab.cross(ac);
  const double scale = ab.squaredNorm() + ac.squaredNorm();
  double d = qp.dot(n);
  const Eigen::Vector3d ap = p - a;
  if (std::abs(d) <= 1e-14 * scale * std::sqrt(qp.squaredNorm() + 1e-300)) {
    // Parallel to the plane: intersects only if in the plane and crossing the triangle; the
    // earliest point is where p->q first touches the triangle's edges (or p itself).
    if (std::abs(ap.dot(n)) > 1e-12 * scale * std::sqrt(scale)) return -1.0;
    const TrianglePoint tp = closest_point_on_triangle(p, a, b, c);
    if ((tp.point - p).squaredNorm() <= 1e-24 * scale) return 0.0;
    double best = -1.0;
    const Eigen::Vector3d corners[3] = {a, b, c};
    for (int k = 0; k < 3; ++k) {
      double s = 0.0, t = 0.0;
      if (segment_segment(p, q, corners[k], corners[(k + 1) % 3], s, t) <= 1e-24 * scale && (best < 0.0 || s < best))
        best = s;
    }
    return best;
  }
  // Moller-Trumbore in Ericson's form (5.3.6), both sides of the triangle.
  const Eigen::Vector3d e = qp.cross(ap);
  double t = ap.dot(n), v = ac.dot(e), w = -ab.dot(e);
  if (d < 0.0) {
    d = -d;
    t = -t;
    v = -v;
    w = -w;
  }
  if (t < 0.0 || t > d || v < 0.0 || w < 0.0 || v + w > d) return -1.0;
  return t / d;
}

MCRSIM_KERNEL WallCrossing first_wall_crossing(const CollisionMesh& mesh, std::span<const Eigen::Vector3d> old_nodes,
                                               std::span<const Eigen::Vector3d> new_nodes) {
  if (old_nodes.size() != new_nodes.size())
    throw std::invalid_argument("first_wall_crossing: old and new node chains differ in length");
  WallCrossing best;
  auto record = [&](double fraction, int segment, double parameter, const Eigen::Vector3d& point, int triangle) {
    if (!best.crossed || fraction < best.fraction) {
      best.crossed = true;
      best.fraction = fraction;
      best.segment = segment;
      best.parameter = parameter;
      best.point = point;
      best.triangle = triangle;
      best.wall_normal = mesh.face_normal(triangle);
    }
  };
  const std::size_t n = old_nodes.size();
  auto node_path = [&](std::size_t i, int t) {
    const double f = segment_triangle_intersection(old_nodes[i], new_nodes[i], mesh.vertex(t, 0), mesh.vertex(t, 1),
                                                   mesh.vertex(t, 2));
    if (f < 0.0) return;
    // A node is reported as the end of the segment before it (parameter 1), except node 0.
    const int segment = n == 1 ? -1 : (i == 0 ? 0 : static_cast<int>(i) - 1);
    record(f, segment, i == 0 ? 0.0 : 1.0, old_nodes[i] + f * (new_nodes[i] - old_nodes[i]), t);
  };
  if (n == 1) {
    Aabb box;
    box.grow(old_nodes[0]);
    box.grow(new_nodes[0]);
    mesh.tree().for_each_overlapping(box, [&](int t) { node_path(0, t); });
    return best;
  }

  for (std::size_t i = 0; i + 1 < n; ++i) {
    const Eigen::Vector3d &a0 = old_nodes[i], &b0 = old_nodes[i + 1];
    const Eigen::Vector3d da = new_nodes[i] - a0, db = new_nodes[i + 1] - b0;
    Aabb box;
    box.grow(a0);
    box.grow(b0);
    box.grow(new_nodes[i]);
    box.grow(new_nodes[i + 1]);
    const double length_scale = (box.upper - box.lower).norm() + 1e-300;
    mesh.tree().for_each_overlapping(box, [&](int t) {
      // Every point of the moving segment is a convex combination of its four end positions: if
      // all four lie strictly on one side of the triangle's plane, nothing can touch it.
      const Eigen::Vector3d& normal = mesh.face_normal(t);
      const Eigen::Vector3d& v0 = mesh.vertex(t, 0);
      const double s0 = normal.dot(a0 - v0), s1 = normal.dot(b0 - v0), s2 = normal.dot(new_nodes[i] - v0),
                   s3 = normal.dot(new_nodes[i + 1] - v0);
      const double margin = 1e-12 * length_scale;
      if ((s0 > margin && s1 > margin && s2 > margin && s3 > margin) ||
          (s0 < -margin && s1 < -margin && s2 < -margin && s3 < -margin))
        return;

      // 1. The segment already passes through the triangle at the start of the step.
      const double s = segment_triangle_intersection(a0, b0, v0, mesh.vertex(t, 1), mesh.vertex(t, 2));
      if (s >= 0.0) {
        record(0.0, static_cast<int>(i), s, a0 + s * (b0 - a0), t);
        return;
      }
      // 2. Node paths against the triangle (vertex-face); the last node belongs to the last segment.
      node_path(i, t);
      if (i + 2 == n) node_path(i + 1, t);

      // 3. The moving segment against the triangle's edges (edge-edge). Coplanarity of a(f) b(f)
      //    with the edge c d: ((a - c) x (b - c)) . (d - c) = 0, quadratic in f as the mesh is static.
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3d &c = mesh.vertex(t, k), &d = mesh.vertex(t, (k + 1) % 3);
        const Eigen::Vector3d e = d - c;
        const Eigen::Vector3d u0 = a0 - c, w0 = b0 - c;
        // (u0 + f da) x (w0 + f db) = u0 x w0 + f (u0 x db + da x w0) + f^2 (da x db)
        const double c0 = u0.cross(w0).dot(e);
        const double c1 = (u0.cross(db) + da.cross(w0)).dot(e);
        const double c2 = da.cross(db).dot(e);
        const double scale = length_scale * length_scale * e.norm();
        std::array<double, 2> roots{};
        const int count = roots_in_unit_interval(c2, c1, c0, scale, roots);
        for (int r = 0; r < count; ++r) {
          const double f = roots[static_cast<std::size_t>(r)];
          if (best.crossed && f >= best.fraction) break;
          const Eigen::Vector3d a = a0 + f * da, b = b0 + f * db;
          double sa = 0.0, te = 0.0;
          const double d2 = segment_segment(a, b, c, d, sa, te);
          if (d2 <= 1e-20 * length_scale * length_scale) {
            record(f, static_cast<int>(i), sa, a + sa * (b - a), t);
            break;
          }
        }
      }
    });
    if (best.crossed && best.fraction == 0.0) return best;
  }
  return best;
}

}  // namespace mcrsim
