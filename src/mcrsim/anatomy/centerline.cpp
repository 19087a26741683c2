#include "mcrsim/anatomy/centerline.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace mcrsim::anatomy {
namespace {

// Centripetal Catmull-Rom (alpha = 1/2) on the segment p1 -> p2, u in [0, 1], evaluated with the
// Barry-Goldman pyramid. Centripetal knots never form cusps or self-intersections within a segment,
// which uniform knots do when control points are unevenly spaced.
Eigen::Vector3d catmull_rom(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& p2,
                            const Eigen::Vector3d& p3, double u) {
  const auto knot = [](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
    return std::max(std::sqrt((b - a).norm()), 1e-12);
  };
  const double t0 = 0.0;
  const double t1 = t0 + knot(p0, p1);
  const double t2 = t1 + knot(p1, p2);
  const double t3 = t2 + knot(p2, p3);
  const double t = t1 + u * (t2 - t1);
  const Eigen::Vector3d a1 = (t1 - t) / (t1 - t0) * p0 + (t - t0) / (t1 - t0) * p1;
  const Eigen::Vector3d a2 = (t2 - t) / (t2 - t1) * p1 + (t - t1) / (t2 - t1) * p2;
  const Eigen::Vector3d a3 = (t3 - t) / (t3 - t2) * p2 + (t - t2) / (t3 - t2) * p3;
  const Eigen::Vector3d b1 = (t2 - t) / (t2 - t0) * a1 + (t - t0) / (t2 - t0) * a2;
  const Eigen::Vector3d b2 = (t3 - t) / (t3 - t1) * a2 + (t - t1) / (t3 - t1) * a3;
  return (t2 - t) / (t2 - t1) * b1 + (t - t1) / (t2 - t1) * b2;
}

}  // namespace

Centerline::Centerline(std::string name, const std::vector<ControlPoint>& control, double spacing)
    : name_(std::move(name)) {
  if (control.size() < 2) throw std::invalid_argument("centerline '" + name_ + "': needs two control points");
  if (!(spacing > 0.0)) throw std::invalid_argument("centerline '" + name_ + "': spacing must be positive");
  for (std::size_t i = 0; i + 1 < control.size(); ++i) {
    if ((control[i + 1].position - control[i].position).norm() <= 0.0)
      throw std::invalid_argument("centerline '" + name_ + "': repeated control point");
  }
  for (const auto& c : control) {
    if (!(c.radius > 0.0)) throw std::invalid_argument("centerline '" + name_ + "': radius must be positive");
  }

  // 1. Dense polyline of the spline. The phantom points beyond the ends are extrapolated quadratically
  //    (linearly for two control points), so that the end spans keep the curvature of their neighbours
  //    instead of straightening out.
  const std::size_t n = control.size();
  const auto ctrl = [&](std::ptrdiff_t i) -> Eigen::Vector3d {
    const auto& c = control;
    if (i < 0)
      return n > 2 ? Eigen::Vector3d(3.0 * c[0].position - 3.0 * c[1].position + c[2].position)
                   : Eigen::Vector3d(2.0 * c[0].position - c[1].position);
    if (i >= static_cast<std::ptrdiff_t>(n))
      return n > 2 ? Eigen::Vector3d(3.0 * c[n - 1].position - 3.0 * c[n - 2].position + c[n - 3].position)
                   : Eigen::Vector3d(2.0 * c[n - 1].position - c[n - 2].position);
    return control[static_cast<std::size_t>(i)].position;
  };
  constexpr int kSubsteps = 256;
  std::vector<Eigen::Vector3d> dense{control[0].position};
  std::vector<double> dense_radius{control[0].radius};
  for (std::size_t i = 0; i + 1 < n; ++i) {
    const auto k = static_cast<std::ptrdiff_t>(i);
    for (int j = 1; j <= kSubsteps; ++j) {
      const double u = static_cast<double>(j) / kSubsteps;
      dense.push_back(catmull_rom(ctrl(k - 1), ctrl(k), ctrl(k + 1), ctrl(k + 2), u));
      dense_radius.push_back((1.0 - u) * control[i].radius + u * control[i + 1].radius);
    }
  }
  std::vector<double> dense_s(dense.size(), 0.0);
  for (std::size_t i = 1; i < dense.size(); ++i) dense_s[i] = dense_s[i - 1] + (dense[i] - dense[i - 1]).norm();

  // 2. Uniform resampling in arc length.
  const double total = dense_s.back();
  const auto count = static_cast<std::size_t>(std::max(1.0, std::ceil(total / spacing)));
  std::size_t j = 0;
  for (std::size_t i = 0; i <= count; ++i) {
    const double s = total * static_cast<double>(i) / static_cast<double>(count);
    while (j + 2 < dense_s.size() && dense_s[j + 1] < s) ++j;
    const double span = dense_s[j + 1] - dense_s[j];
    const double t = span > 0.0 ? std::clamp((s - dense_s[j]) / span, 0.0, 1.0) : 0.0;
    points_.push_back((1.0 - t) * dense[j] + t * dense[j + 1]);
    radius_.push_back((1.0 - t) * dense_radius[j] + t * dense_radius[j + 1]);
  }
  // Arc length of the resampled polyline itself, so that s, positions and distances agree exactly.
  s_.assign(points_.size(), 0.0);
  for (std::size_t i = 1; i < points_.size(); ++i) s_[i] = s_[i - 1] + (points_[i] - points_[i - 1]).norm();
}

Centerline::Centerline(std::string name, std::vector<Eigen::Vector3d> points, std::vector<double> radii)
    : name_(std::move(name)), points_(std::move(points)), radius_(std::move(radii)) {
  if (points_.size() < 2 || radius_.size() != points_.size())
    throw std::invalid_argument("centerline '" + name_ + "': needs two samples, one radius per sample");
  s_.assign(points_.size(), 0.0);
  for (std::size_t i = 1; i < points_.size(); ++i) {
    const double step = (points_[i] - points_[i - 1]).norm();
    if (!(step > 0.0)) throw std::invalid_argument("centerline '" + name_ + "': repeated sample");
    s_[i] = s_[i - 1] + step;
  }
  for (double r : radius_) {
    if (!(r > 0.0)) throw std::invalid_argument("centerline '" + name_ + "': radius must be positive");
  }
}

std::size_t Centerline::segment_at(double s, double& t) const {
  const double sc = std::clamp(s, 0.0, s_.back());
  auto it = std::upper_bound(s_.begin(), s_.end(), sc);
  std::size_t i = it == s_.begin() ? 0 : static_cast<std::size_t>(it - s_.begin()) - 1;
  i = std::min(i, s_.size() - 2);
  const double span = s_[i + 1] - s_[i];
  t = span > 0.0 ? std::clamp((sc - s_[i]) / span, 0.0, 1.0) : 0.0;
  return i;
}

Eigen::Vector3d Centerline::position(double s) const {
  double t = 0.0;
  const std::size_t i = segment_at(s, t);
  return (1.0 - t) * points_[i] + t * points_[i + 1];
}

Eigen::Vector3d Centerline::tangent(double s) const {
  // Blend the two neighbouring segment directions so that the tangent is continuous along s.
  double t = 0.0;
  const std::size_t i = segment_at(s, t);
  const Eigen::Vector3d here = (points_[i + 1] - points_[i]).normalized();
  const std::size_t k = t < 0.5 ? (i == 0 ? 0 : i - 1) : std::min(i + 1, points_.size() - 2);
  const Eigen::Vector3d there = (points_[k + 1] - points_[k]).normalized();
  const double w = std::abs(t - 0.5);
  return ((1.0 - w) * here + w * there).normalized();
}

double Centerline::radius(double s) const {
  double t = 0.0;
  const std::size_t i = segment_at(s, t);
  return (1.0 - t) * radius_[i] + t * radius_[i + 1];
}

CenterlineProjection Centerline::project(const Eigen::Vector3d& p) const {
  CenterlineProjection best;
  best.distance = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i + 1 < points_.size(); ++i) {
    const Eigen::Vector3d d = points_[i + 1] - points_[i];
    const double len2 = d.squaredNorm();
    const double t = len2 > 0.0 ? std::clamp((p - points_[i]).dot(d) / len2, 0.0, 1.0) : 0.0;
    const Eigen::Vector3d q = points_[i] + t * d;
    const double dist = (p - q).norm();
    if (dist < best.distance) {
      best.distance = dist;
      best.s = s_[i] + t * (s_[i + 1] - s_[i]);
      best.radius = (1.0 - t) * radius_[i] + t * radius_[i + 1];
      best.point = q;
    }
  }
  return best;
}

}  // namespace mcrsim::anatomy
