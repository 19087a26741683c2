#include "mcrsim/contact/aabb_tree.hpp"

#include <algorithm>
#include <numeric>

namespace mcrsim {

AabbTree::AabbTree(const std::vector<Aabb>& boxes, int leaf_size) {
  const int n = static_cast<int>(boxes.size());
  if (n == 0) return;
  leaf_size = std::max(leaf_size, 1);
  order_.resize(boxes.size());
  std::iota(order_.begin(), order_.end(), 0);
  std::vector<Eigen::Vector3d> centers(boxes.size());
  for (std::size_t i = 0; i < boxes.size(); ++i) centers[i] = boxes[i].center();
  nodes_.reserve(2 * boxes.size());
  nodes_.emplace_back();

  // Top-down median split on the longest axis of the centroid bounds: depth is O(log n), so the
  // fixed 64-entry traversal stacks cannot overflow for any mesh that fits in memory.
  struct Task {
    int node, begin, end;
  };
  std::vector<Task> tasks{{0, 0, n}};
  while (!tasks.empty()) {
    const Task task = tasks.back();
    tasks.pop_back();
    Aabb box, centroid_box;
    for (int i = task.begin; i < task.end; ++i) {
      box.grow(boxes[static_cast<std::size_t>(order_[static_cast<std::size_t>(i)])]);
      centroid_box.grow(centers[static_cast<std::size_t>(order_[static_cast<std::size_t>(i)])]);
    }
    nodes_[static_cast<std::size_t>(task.node)].box = box;
    const int count = task.end - task.begin;
    if (count <= leaf_size) {
      nodes_[static_cast<std::size_t>(task.node)].first = task.begin;
      nodes_[static_cast<std::size_t>(task.node)].count = count;
      continue;
    }
    int axis = 0;
    (centroid_box.upper - centroid_box.lower).maxCoeff(&axis);
    const int mid = task.begin + count / 2;
    std::nth_element(order_.begin() + task.begin, order_.begin() + mid, order_.begin() + task.end, [&](int a, int b) {
      const double ca = centers[static_cast<std::size_t>(a)][axis], cb = centers[static_cast<std::size_t>(b)][axis];
      return ca < cb || (ca == cb && a < b);
    });
    const int left = static_cast<int>(nodes_.size());
    nodes_.emplace_back();
    nodes_.emplace_back();
    nodes_[static_cast<std::size_t>(task.node)].first = left;
    nodes_[static_cast<std::size_t>(task.node)].count = 0;
    tasks.push_back({left, task.begin, mid});
    tasks.push_back({left + 1, mid, task.end});
  }
}

}  // namespace mcrsim
