#include "mcrsim/tracking/phantom_layer.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace mcrsim::tracking {
namespace {

struct Crossing {
  double x;
  int direction;  // +1: the segment runs towards +y
};

// Crossings of the horizontal line at `y` with every segment, half-open in y so that a line through a
// vertex shared by two segments counts it once.
std::vector<Crossing> row_crossings(const MeshSection& section, double y) {
  std::vector<Crossing> out;
  for (const auto& [a, b] : section.segments) {
    const bool up = a.y() <= y && y < b.y();
    const bool down = b.y() <= y && y < a.y();
    if (!up && !down) continue;
    const double x = a.x() + (y - a.y()) * (b.x() - a.x()) / (b.y() - a.y());
    out.push_back({x, up ? 1 : -1});
  }
  std::sort(out.begin(), out.end(), [](const Crossing& l, const Crossing& r) { return l.x < r.x; });
  return out;
}

// Free space on the left of each segment: scanning a row towards +x, a segment running down (-y) is
// entered from its right, i.e. from the wall into free space, and raises the winding number.
bool solid_at_winding(int winding, int far_field_solid) { return winding + (1 - far_field_solid) <= 0; }

}  // namespace

bool MeshSection::solid(const Eigen::Vector2d& p) const {
  int winding = 0;
  for (const Crossing& c : row_crossings(*this, p.y())) {
    if (c.x >= p.x()) break;
    winding -= c.direction;
  }
  return solid_at_winding(winding, far_field_solid);
}

MeshSection slice_mesh(const TriangleMesh& mesh, double height) {
  MeshSection section;
  section.height = height;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d v[3] = {mesh.vertices[static_cast<std::size_t>(t[0])],
                                  mesh.vertices[static_cast<std::size_t>(t[1])],
                                  mesh.vertices[static_cast<std::size_t>(t[2])]};
    // A vertex on the plane counts as above it, so that neighbouring triangles agree on every edge.
    bool above[3];
    int count_above = 0;
    for (int i = 0; i < 3; ++i) {
      above[i] = v[i].z() >= height;
      count_above += above[i] ? 1 : 0;
    }
    if (count_above == 0 || count_above == 3) continue;
    Eigen::Vector2d ends[2];
    int found = 0;
    for (int i = 0; i < 3; ++i) {
      const int j = (i + 1) % 3;
      if (above[i] == above[j]) continue;
      // From the vertex of lower index, so that the two triangles of an edge cut it at the same point to
      // the last bit (a row through that point then meets exactly one of their segments).
      const bool forward = t[i] < t[j];
      const Eigen::Vector3d& p = forward ? v[i] : v[j];
      const Eigen::Vector3d& q = forward ? v[j] : v[i];
      const double s = (height - p.z()) / (q.z() - p.z());
      ends[found++] = (p + s * (q - p)).head<2>();
    }
    if (found != 2 || (ends[1] - ends[0]).squaredNorm() == 0.0) continue;
    const Eigen::Vector3d normal = (v[1] - v[0]).cross(v[2] - v[0]);
    const Eigen::Vector2d d = ends[1] - ends[0];
    const Eigen::Vector2d left(-d.y(), d.x());
    if (left.dot(normal.head<2>()) < 0.0) std::swap(ends[0], ends[1]);
    section.segments.push_back({ends[0], ends[1]});
  }
  if (section.segments.empty()) return section;

  // The far field: along a row through the leftmost segment, the first boundary met from -infinity either
  // leads into free space (the section bounds a lumen, the far field is a wall) or into a wall.
  const std::array<Eigen::Vector2d, 2>* leftmost = nullptr;
  for (const auto& s : section.segments) {
    if (s[0].y() == s[1].y()) continue;
    if (!leftmost || std::min(s[0].x(), s[1].x()) < std::min((*leftmost)[0].x(), (*leftmost)[1].x())) leftmost = &s;
  }
  section.far_field_solid = 1;
  if (leftmost) {
    const auto crossings = row_crossings(section, 0.5 * ((*leftmost)[0].y() + (*leftmost)[1].y()));
    if (!crossings.empty() && crossings.front().direction > 0) section.far_field_solid = 0;
  }
  return section;
}

cv::Mat solid_mask(const MeshSection& section, const PixelMapping& mapping, cv::Size size) {
  cv::Mat mask(size, CV_8U, cv::Scalar(0));
  if (section.empty()) return mask;
  for (int v = 0; v < size.height; ++v) {
    const double y = mapping.to_phantom(cv::Point2d(0.0, v)).y();
    const auto crossings = row_crossings(section, y);
    auto* row = mask.ptr<unsigned char>(v);
    int winding = 0;
    double from = -std::numeric_limits<double>::infinity();
    // Each span between consecutive crossings has one winding number; fill the pixels whose centres lie in
    // a solid span.
    for (std::size_t i = 0; i <= crossings.size(); ++i) {
      const double to = i < crossings.size() ? mapping.origin_px.x + mapping.scale * crossings[i].x
                                             : std::numeric_limits<double>::infinity();
      if (solid_at_winding(winding, section.far_field_solid)) {
        const double width = size.width;
        const double lo = std::clamp(std::ceil(from), 0.0, width);
        const double hi = std::clamp(std::ceil(to), 0.0, width);
        for (int u = static_cast<int>(lo); u < static_cast<int>(hi); ++u) row[u] = 255;
      }
      if (i < crossings.size()) winding -= crossings[i].direction;
      from = to;
    }
  }
  return mask;
}

void PhantomLayer::draw(cv::Mat& frame, const PixelMapping& mapping) {
  if (section.empty()) return;
  if (mask_.empty() || mask_.size() != frame.size() || mask_mapping_.scale != mapping.scale ||
      mask_mapping_.origin_px != mapping.origin_px) {
    mask_ = solid_mask(section, mapping, frame.size());
    mask_mapping_ = mapping;
  }
  frame.setTo(colour, mask_);
}

}  // namespace mcrsim::tracking
