#pragma once
// A static bounding-volume hierarchy of axis-aligned boxes: built once per mesh, queried every step.
#include <Eigen/Core>
#include <limits>
#include <vector>

namespace mcrsim {

struct Aabb {
  Eigen::Vector3d lower = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d upper = Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity());

  void grow(const Eigen::Vector3d& p) {
    lower = lower.cwiseMin(p);
    upper = upper.cwiseMax(p);
  }
  void grow(const Aabb& b) {
    lower = lower.cwiseMin(b.lower);
    upper = upper.cwiseMax(b.upper);
  }
  Aabb inflated(double margin) const { return Aabb{lower.array() - margin, upper.array() + margin}; }
  bool overlaps(const Aabb& b) const {
    return (lower.array() <= b.upper.array()).all() && (b.lower.array() <= upper.array()).all();
  }
  double squared_distance(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d d = (lower - p).cwiseMax(p - upper).cwiseMax(0.0);
    return d.squaredNorm();
  }
  Eigen::Vector3d center() const { return 0.5 * (lower + upper); }
};

class AabbTree {
 public:
  AabbTree() = default;
  // One box per primitive; primitives are referred to by their index in `boxes`.
  explicit AabbTree(const std::vector<Aabb>& boxes, int leaf_size = 4);

  bool empty() const { return nodes_.empty(); }
  std::size_t node_count() const { return nodes_.size(); }

  // Calls visit(primitive) for every primitive whose box overlaps `box`.
  template <class Visit>
  void for_each_overlapping(const Aabb& box, Visit&& visit) const {
    if (nodes_.empty()) return;
    int stack[64];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const Node& n = nodes_[static_cast<std::size_t>(stack[--top])];
      if (!n.box.overlaps(box)) continue;
      if (n.count > 0) {
        for (int i = 0; i < n.count; ++i) visit(order_[static_cast<std::size_t>(n.first + i)]);
      } else {
        stack[top++] = n.first;      // left child
        stack[top++] = n.first + 1;  // right child
      }
    }
  }

  // Nearest-primitive search. squared_distance(primitive) returns the primitive's squared distance
  // to the query point p; boxes farther than the best so far (initially `best_squared`) are skipped.
  // Returns the best primitive (or -1) and updates best_squared.
  template <class SquaredDistance>
  int nearest(const Eigen::Vector3d& p, double& best_squared, SquaredDistance&& squared_distance) const {
    int best = -1;
    if (nodes_.empty()) return best;
    int stack[64];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const Node& n = nodes_[static_cast<std::size_t>(stack[--top])];
      if (n.box.squared_distance(p) > best_squared) continue;
      if (n.count > 0) {
        for (int i = 0; i < n.count; ++i) {
          const int prim = order_[static_cast<std::size_t>(n.first + i)];
          const double d2 = squared_distance(prim);
          if (d2 < best_squared) {
            best_squared = d2;
            best = prim;
          }
        }
      } else {
        // Near child last so it is popped first: the best distance shrinks early and prunes more.
        const double dl = nodes_[static_cast<std::size_t>(n.first)].box.squared_distance(p);
        const double dr = nodes_[static_cast<std::size_t>(n.first + 1)].box.squared_distance(p);
        if (dl < dr) {
          stack[top++] = n.first + 1;
          stack[top++] = n.first;
        } else {
          stack[top++] = n.first;
          stack[top++] = n.first + 1;
        }
      }
    }
    return best;
  }

 private:
  struct Node {
    Aabb box;
    int first = 0;  // leaf: first index into order_; inner: index of the left child (right is first + 1)
    int count = 0;  // leaf: number of primitives; inner: 0
  };
  std::vector<Node> nodes_;
  std::vector<int> order_;
};

}  // namespace mcrsim
