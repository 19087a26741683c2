#pragma once
// The phantom in a top-view frame: the cross-section of the scene's wall meshes at the instrument's
// height, the solid parts filled in a neutral grey (no saturation, so the marker segmentation never
// sees it).
//
// Each wall triangle cut by the plane z = z0 gives a segment, oriented so that the free space (the side
// the triangle's normal faces) lies on its left. Along each image row the winding number of these
// segments counts how many boundaries into free space lie to the left of a pixel; a pixel is free when
// it is inside at least one lumen. Whether the far field is solid (a lumen mesh: a vessel, the plate of a
// planar phantom) or free (a closed obstacle with outward normals) follows from the orientation of the
// outermost boundary. Triangles lying in the plane (a floor exactly at z0) do not cut it and are left
// out: slice between floor and lid.
#include <Eigen/Core>
#include <array>
#include <opencv2/core.hpp>
#include <vector>

#include "mcrsim/contact/triangle_mesh.hpp"
#include "mcrsim/tracking/pixel_mapping.hpp"

namespace mcrsim::tracking {

struct MeshSection {
  // Segments (start, end) in the phantom frame (m), free space on the left of start -> end.
  std::vector<std::array<Eigen::Vector2d, 2>> segments;
  // +1 when the space far from every wall is solid (the section bounds a lumen), 0 when it is free.
  int far_field_solid = 0;
  double height = 0.0;  // z0, m

  bool empty() const { return segments.empty(); }
  // Whether a point of the plane is inside a wall (exactly on a boundary: either).
  bool solid(const Eigen::Vector2d& p) const;
};

MeshSection slice_mesh(const TriangleMesh& mesh, double height);

// Pixel mask (CV_8U, 255 = solid) of a section for a frame of `size` under `mapping`, sampled at pixel
// centres.
cv::Mat solid_mask(const MeshSection& section, const PixelMapping& mapping, cv::Size size);

// A background layer for RenderOptions: the section's solid parts in `colour`, the mask computed once
// per mapping and frame size.
struct PhantomLayer {
  MeshSection section;
  cv::Scalar colour{170, 170, 170};  // BGR, neutral grey

  void draw(cv::Mat& frame, const PixelMapping& mapping);

 private:
  cv::Mat mask_;
  PixelMapping mask_mapping_;
};

}  // namespace mcrsim::tracking
