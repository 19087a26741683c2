#pragma once
// Top-view camera model shared by the renderer and the tracker: the phantom frame (x right, y up, metres)
// maps onto image pixels (u right, v down) by a scale and the pixel of the phantom's origin. Pixel
// coordinates refer to pixel centres, as OpenCV draws and as image moments measure.
#include <Eigen/Core>
#include <opencv2/core.hpp>

namespace mcrsim::tracking {

struct PixelMapping {
  double scale = 4905.0;  // px per m (the reference camera: 981 px across the 0.2 m phantom)
  cv::Point2d origin_px{500.0, 500.0};

  cv::Point2d to_pixel(const Eigen::Vector2d& phantom) const {
    return {origin_px.x + scale * phantom.x(), origin_px.y - scale * phantom.y()};
  }
  Eigen::Vector2d to_phantom(const cv::Point2d& pixel) const {
    return {(pixel.x - origin_px.x) / scale, -(pixel.y - origin_px.y) / scale};
  }
};

}  // namespace mcrsim::tracking
