#include "mcrsim/tracking/top_view_renderer.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <vector>

#include "mcrsim/core/error.hpp"

namespace mcrsim::tracking {
namespace {

// OpenCV draws at sub-pixel positions given in fixed point with this many fractional bits.
constexpr int kShift = 8;
constexpr double kFixedPoint = 1 << kShift;

cv::Point fixed(const cv::Point2d& p) {
  return {static_cast<int>(std::lround(p.x * kFixedPoint)), static_cast<int>(std::lround(p.y * kFixedPoint))};
}

int fixed_length(double pixels) { return static_cast<int>(std::lround(pixels * kFixedPoint)); }

int line_width(double pixels) { return std::max(1, static_cast<int>(std::lround(pixels))); }

}  // namespace

bool is_video_path(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".avi" || ext == ".mp4" || ext == ".mkv" || ext == ".mov";
}

cv::Mat render_top_view(const InstrumentShape& shape, const RenderOptions& options) {
  cv::Mat frame(options.size, CV_8UC3, options.style.background);
  const PixelMapping& map = options.mapping;
  if (options.background_layer) options.background_layer(frame, map);

  const RenderStyle& style = options.style;
  std::vector<cv::Point> polyline;
  polyline.reserve(shape.nodes.size());
  for (const auto& node : shape.nodes) polyline.push_back(fixed(map.to_pixel(node.head<2>())));
  if (polyline.size() >= 2) {
    cv::polylines(frame, polyline, false, style.instrument, line_width(style.outer_diameter * map.scale), cv::LINE_AA,
                  kShift);
  }

  const Eigen::Vector2d tip = shape.tip_position.head<2>();
  Eigen::Vector2d direction = shape.tip_direction().head<2>();
  // A tip pointing along the view axis has no planar direction; draw the markers on top of each other.
  direction = direction.norm() > 1e-12 ? direction.normalized() : Eigen::Vector2d::Zero();
  const Eigen::Vector2d green = tip - style.marker_spacing * direction;
  const int radius = fixed_length(0.5 * style.marker_diameter * map.scale);
  cv::circle(frame, fixed(map.to_pixel(green)), radius, style.green_marker, cv::FILLED, cv::LINE_AA, kShift);
  cv::circle(frame, fixed(map.to_pixel(tip)), radius, style.blue_marker, cv::FILLED, cv::LINE_AA, kShift);
  return frame;
}

std::size_t render_run(const RunRecording& run, const RenderOptions& options, double fps,
                       const std::filesystem::path& out, const RenderProgress& progress) {
  if (run.steps.empty()) throw InputError(out.string(), "", "expected a run with at least one recorded step");
  if (!(fps > 0.0)) throw InputError("command line", "--fps", "expected a positive frame rate");
  const auto frames = static_cast<std::size_t>(std::floor(run.steps.back().time * fps + 1e-9)) + 1;

  cv::VideoWriter video;
  if (is_video_path(out)) {
    if (out.has_parent_path()) std::filesystem::create_directories(out.parent_path());
    const std::string ext = out.extension().string();
    const int fourcc = (ext == ".avi" || ext == ".AVI") ? cv::VideoWriter::fourcc('M', 'J', 'P', 'G')
                                                        : cv::VideoWriter::fourcc('m', 'p', '4', 'v');
    if (!video.open(out.string(), fourcc, fps, options.size)) {
      throw InputError(out.string(), "--out", "expected a video file OpenCV can write (try .avi or a folder)");
    }
  } else {
    std::error_code ec;
    std::filesystem::create_directories(out, ec);
    if (ec) throw InputError(out.string(), "--out", "expected a folder that can be created: " + ec.message());
  }

  for (std::size_t k = 0; k < frames; ++k) {
    const double t = static_cast<double>(k) / fps;
    const cv::Mat frame = render_top_view(run.nearest(t), options);
    if (video.isOpened()) {
      video.write(frame);
    } else {
      char name[32];
      std::snprintf(name, sizeof name, "frame_%06zu.png", k);
      if (!cv::imwrite((out / name).string(), frame)) {
        throw InputError((out / name).string(), "--out", "expected a writable image file");
      }
    }
    if (progress.on_frame) progress.on_frame(k + 1, frames);
  }
  return frames;
}

}  // namespace mcrsim::tracking
