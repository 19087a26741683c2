#include "mcrsim/anatomy/implicit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace mcrsim::anatomy {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Stands in for "unbounded" in boxes; far beyond any anatomy, small enough to stay finite in sums.
constexpr double kFar = 1e3;

Eigen::AlignedBox3d everywhere() { return {Eigen::Vector3d::Constant(-kFar), Eigen::Vector3d::Constant(kFar)}; }

// A swept sphere along a polyline. The distance is the minimum over segments of |p - q| - r(q), q the
// closest point of the segment: exact for a constant radius, a close bound for radii that vary slowly.
// A hierarchy of segment ranges prunes segments far from the query.
class Tube final : public Implicit {
 public:
  Tube(const Centerline& c, TubeEnd start, TubeEnd end, bool planar)
      : points_(c.points()), radii_(c.radii()), start_(start), end_(end), planar_(planar) {
    if (points_.size() < 2) throw std::invalid_argument("tube: centerline needs two samples");
    if (planar_) {
      for (auto& p : points_) p.z() = 0.0;
    }
    start_axis_ = (points_[1] - points_[0]).normalized();
    end_axis_ = (points_.back() - points_[points_.size() - 2]).normalized();
    build(0, points_.size() - 1);
  }

  double value(const Eigen::Vector3d& p_in) const override {
    Eigen::Vector3d p = p_in;
    if (planar_) p.z() = 0.0;
    double best = kInf;
    query(0, p, best);
    // A flat end is the tube cut by the end plane, applied only near the end so that a vessel that
    // curves back across that plane elsewhere is left alone.
    if (start_ == TubeEnd::flat) best = cut(best, p, points_.front(), -start_axis_, radii_.front());
    if (end_ == TubeEnd::flat) best = cut(best, p, points_.back(), end_axis_, radii_.back());
    return best;
  }

  Eigen::AlignedBox3d bounds() const override {
    Eigen::AlignedBox3d b = nodes_[0].box;
    b.min().array() -= nodes_[0].max_radius;
    b.max().array() += nodes_[0].max_radius;
    if (planar_) {
      b.min().z() = -kFar;
      b.max().z() = kFar;
    }
    return b;
  }

 private:
  struct Node {
    Eigen::AlignedBox3d box;  // of the sample points of segments [first, last)
    double max_radius = 0.0;
    std::size_t first = 0, last = 0;  // segment range
    std::size_t left = 0, right = 0;  // children; 0 for a leaf
  };

  std::size_t build(std::size_t first, std::size_t last) {
    const std::size_t index = nodes_.size();
    nodes_.push_back({});
    Node node;
    node.first = first;
    node.last = last;
    node.box = Eigen::AlignedBox3d(points_[first]);
    for (std::size_t i = first; i <= last; ++i) {
      node.box.extend(points_[i]);
      node.max_radius = std::max(node.max_radius, radii_[i]);
    }
    if (last - first > 4) {
      const std::size_t mid = (first + last) / 2;
      node.left = build(first, mid);
      node.right = build(mid, last);
    }
    nodes_[index] = node;
    return index;
  }

  void query(std::size_t index, const Eigen::Vector3d& p, double& best) const {
    const Node& node = nodes_[index];
    if (node.box.exteriorDistance(p) - node.max_radius >= best) return;
    if (node.left == 0) {
      for (std::size_t i = node.first; i < node.last; ++i) best = std::min(best, segment(i, p));
      return;
    }
    // Nearer child first, so that the farther one is pruned more often.
    const double dl = nodes_[node.left].box.exteriorDistance(p);
    const double dr = nodes_[node.right].box.exteriorDistance(p);
    if (dl <= dr) {
      query(node.left, p, best);
      query(node.right, p, best);
    } else {
      query(node.right, p, best);
      query(node.left, p, best);
    }
  }

  double segment(std::size_t i, const Eigen::Vector3d& p) const {
    const Eigen::Vector3d d = points_[i + 1] - points_[i];
    const double len2 = d.squaredNorm();
    const double t = len2 > 0.0 ? std::clamp((p - points_[i]).dot(d) / len2, 0.0, 1.0) : 0.0;
    return (p - (points_[i] + t * d)).norm() - ((1.0 - t) * radii_[i] + t * radii_[i + 1]);
  }

  static double cut(double d, const Eigen::Vector3d& p, const Eigen::Vector3d& centre, const Eigen::Vector3d& outward,
                    double radius) {
    if ((p - centre).norm() > 3.0 * radius) return d;
    return std::max(d, (p - centre).dot(outward));
  }

  std::vector<Eigen::Vector3d> points_;
  std::vector<double> radii_;
  TubeEnd start_, end_;
  bool planar_;
  Eigen::Vector3d start_axis_, end_axis_;
  std::vector<Node> nodes_;
};

class Sphere final : public Implicit {
 public:
  Sphere(const Eigen::Vector3d& c, double r) : c_(c), r_(r) {}
  double value(const Eigen::Vector3d& p) const override { return (p - c_).norm() - r_; }
  Eigen::AlignedBox3d bounds() const override {
    return {c_ - Eigen::Vector3d::Constant(r_), c_ + Eigen::Vector3d::Constant(r_)};
  }

 private:
  Eigen::Vector3d c_;
  double r_;
};

class Box final : public Implicit {
 public:
  Box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi)
      : centre_((lo + hi) / 2), half_((hi - lo) / 2), lo_(lo), hi_(hi) {}
  double value(const Eigen::Vector3d& p) const override {
    const Eigen::Vector3d q = (p - centre_).cwiseAbs() - half_;
    return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
  }
  Eigen::AlignedBox3d bounds() const override { return {lo_, hi_}; }

 private:
  Eigen::Vector3d centre_, half_, lo_, hi_;
};

class ZCylinder final : public Implicit {
 public:
  ZCylinder(double x, double y, double r) : x_(x), y_(y), r_(r) {}
  double value(const Eigen::Vector3d& p) const override { return std::hypot(p.x() - x_, p.y() - y_) - r_; }
  Eigen::AlignedBox3d bounds() const override {
    return {Eigen::Vector3d(x_ - r_, y_ - r_, -kFar), Eigen::Vector3d(x_ + r_, y_ + r_, kFar)};
  }

 private:
  double x_, y_, r_;
};

class SmoothUnion final : public Implicit {
 public:
  SmoothUnion(std::vector<ImplicitPtr> parts, double k) : parts_(std::move(parts)), k_(k) {
    if (parts_.empty()) throw std::invalid_argument("smooth_union: no parts");
    box_ = parts_[0]->bounds();
    for (const auto& part : parts_) box_.extend(part->bounds());
  }
  double value(const Eigen::Vector3d& p) const override {
    double d = parts_[0]->value(p);
    for (std::size_t i = 1; i < parts_.size(); ++i) d = smooth_min(d, parts_[i]->value(p), k_);
    return d;
  }
  Eigen::AlignedBox3d bounds() const override { return box_; }

 private:
  std::vector<ImplicitPtr> parts_;
  double k_;
  Eigen::AlignedBox3d box_;
};

class Intersection final : public Implicit {
 public:
  explicit Intersection(std::vector<ImplicitPtr> parts) : parts_(std::move(parts)) {
    if (parts_.empty()) throw std::invalid_argument("intersection: no parts");
    box_ = everywhere();
    for (const auto& part : parts_) box_ = box_.intersection(part->bounds());
  }
  double value(const Eigen::Vector3d& p) const override {
    double d = -kInf;
    for (const auto& part : parts_) d = std::max(d, part->value(p));
    return d;
  }
  Eigen::AlignedBox3d bounds() const override { return box_; }

 private:
  std::vector<ImplicitPtr> parts_;
  Eigen::AlignedBox3d box_;
};

class Difference final : public Implicit {
 public:
  Difference(ImplicitPtr a, ImplicitPtr b) : a_(std::move(a)), b_(std::move(b)) {}
  double value(const Eigen::Vector3d& p) const override { return std::max(a_->value(p), -b_->value(p)); }
  Eigen::AlignedBox3d bounds() const override { return a_->bounds(); }

 private:
  ImplicitPtr a_, b_;
};

}  // namespace

double smooth_min(double a, double b, double k) {
  if (k <= 0.0) return std::min(a, b);
  const double h = std::max(k - std::abs(a - b), 0.0) / k;
  return std::min(a, b) - h * h * k / 4.0;
}

ImplicitPtr tube(const Centerline& centerline, TubeEnd start, TubeEnd end) {
  return std::make_shared<Tube>(centerline, start, end, false);
}
ImplicitPtr planar_tube(const Centerline& centerline, TubeEnd start, TubeEnd end) {
  return std::make_shared<Tube>(centerline, start, end, true);
}
ImplicitPtr sphere(const Eigen::Vector3d& centre, double radius) { return std::make_shared<Sphere>(centre, radius); }
ImplicitPtr box(const Eigen::Vector3d& min_corner, const Eigen::Vector3d& max_corner) {
  return std::make_shared<Box>(min_corner, max_corner);
}
ImplicitPtr z_cylinder(double x, double y, double radius) { return std::make_shared<ZCylinder>(x, y, radius); }
ImplicitPtr smooth_union(std::vector<ImplicitPtr> parts, double blend_radius) {
  return std::make_shared<SmoothUnion>(std::move(parts), blend_radius);
}
ImplicitPtr intersection(std::vector<ImplicitPtr> parts) { return std::make_shared<Intersection>(std::move(parts)); }
ImplicitPtr difference(ImplicitPtr a, ImplicitPtr b) {
  return std::make_shared<Difference>(std::move(a), std::move(b));
}

}  // namespace mcrsim::anatomy
