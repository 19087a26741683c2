#pragma once
// Vessel centerlines: a smooth curve through control points, sampled uniformly in arc length, with the
// lumen radius along it. The centerline is what targets, progress metrics and path following use.
#include <Eigen/Core>
#include <string>
#include <vector>

namespace mcrsim::anatomy {

// A control point of a centerline: where the curve passes (m) and the lumen radius there (m).
struct ControlPoint {
  Eigen::Vector3d position;
  double radius;
};

// The closest point of a centerline to a query point.
struct CenterlineProjection {
  double s = 0.0;         // arc length of the closest point, m
  double distance = 0.0;  // from the query point to the closest point, m
  double radius = 0.0;    // lumen radius at the closest point, m
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
};

class Centerline {
 public:
  Centerline() = default;
  // Centripetal Catmull-Rom through `control` (at least two points), resampled every `spacing` metres
  // (or a little less, so that the last sample is the last control point). The radius varies linearly
  // in the spline parameter between control points. Throws std::invalid_argument on bad input.
  Centerline(std::string name, const std::vector<ControlPoint>& control, double spacing);
  // A centerline given by its samples (at least two, distinct consecutive points, positive radii).
  Centerline(std::string name, std::vector<Eigen::Vector3d> points, std::vector<double> radii);

  const std::string& name() const { return name_; }
  std::size_t size() const { return points_.size(); }
  const std::vector<Eigen::Vector3d>& points() const { return points_; }
  const std::vector<double>& arc_length() const { return s_; }  // s of each sample, from 0, m
  const std::vector<double>& radii() const { return radius_; }
  double length() const { return s_.back(); }

  // Position, unit tangent (direction of increasing s) and radius at arc length s (clamped to [0, L]),
  // linear between samples.
  Eigen::Vector3d position(double s) const;
  Eigen::Vector3d tangent(double s) const;
  double radius(double s) const;

  CenterlineProjection project(const Eigen::Vector3d& p) const;

 private:
  std::size_t segment_at(double s, double& t) const;

  std::string name_;
  std::vector<Eigen::Vector3d> points_;
  std::vector<double> s_;
  std::vector<double> radius_;
};

}  // namespace mcrsim::anatomy
