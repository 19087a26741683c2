#include "mcrsim/tracking/marker_tracker.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <string>

#include "mcrsim/core/error.hpp"

namespace mcrsim::tracking {
namespace {

constexpr double kImageFolderFps = 25.0;

struct Blob {
  cv::Point2d centroid;
  int area = 0;
};

std::vector<Blob> segment(const cv::Mat& hsv, const HsvRange& range, const cv::Mat& kernel, int min_area,
                          const cv::Point2d& offset) {
  cv::Mat mask;
  cv::inRange(hsv, range.low, range.high, mask);
  // Opening drops specks and thin strokes of the right hue; closing fills pin-holes inside a marker.
  cv::morphologyEx(mask, mask, cv::MORPH_OPEN, kernel);
  cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, kernel);
  cv::Mat labels, stats, centroids;
  const int count = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  std::vector<Blob> blobs;
  for (int i = 1; i < count; ++i) {  // label 0 is the background
    const int area = stats.at<int>(i, cv::CC_STAT_AREA);
    if (area < min_area) continue;
    blobs.push_back({{centroids.at<double>(i, 0) + offset.x, centroids.at<double>(i, 1) + offset.y}, area});
  }
  return blobs;
}

bool is_image_file(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp" || ext == ".tif" || ext == ".tiff";
}

}  // namespace

std::optional<MarkerPair> detect_markers(const cv::Mat& frame_bgr, const TrackerOptions& options) {
  cv::Rect region(0, 0, frame_bgr.cols, frame_bgr.rows);
  if (options.crop) {
    const cv::Rect clipped = *options.crop & region;
    if (clipped.area() == 0) {
      throw InputError("command line", "--crop",
                       "expected a region inside the " + std::to_string(frame_bgr.cols) + "x" +
                           std::to_string(frame_bgr.rows) + " frame");
    }
    region = clipped;
  }
  cv::Mat hsv;
  cv::cvtColor(frame_bgr(region), hsv, cv::COLOR_BGR2HSV);
  const int k = std::max(1, options.cleaning_kernel);
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_ELLIPSE, {k, k});
  const cv::Point2d offset(region.x, region.y);
  const auto greens = segment(hsv, options.green, kernel, options.min_blob_area, offset);
  const auto blues = segment(hsv, options.blue, kernel, options.min_blob_area, offset);

  const double min_px = options.min_pair_distance * options.mapping.scale;
  const double max_px = options.max_pair_distance * options.mapping.scale;
  std::optional<MarkerPair> best;
  int best_area = 0;
  for (const auto& g : greens) {
    for (const auto& b : blues) {
      const double d = std::hypot(b.centroid.x - g.centroid.x, b.centroid.y - g.centroid.y);
      if (d < min_px || d > max_px) continue;
      if (!best || g.area + b.area > best_area) {
        best = MarkerPair{g.centroid, b.centroid, d};
        best_area = g.area + b.area;
      }
    }
  }
  return best;
}

TrackedTip tip_from_markers(const MarkerPair& pair, double time, const PixelMapping& mapping) {
  const Eigen::Vector2d tip = mapping.to_phantom(pair.blue_px);
  const Eigen::Vector2d direction = tip - mapping.to_phantom(pair.green_px);
  return {time, tip.x(), tip.y(), std::atan2(direction.x(), direction.y())};
}

TrackResult track_source(const std::filesystem::path& video_or_dir, const TrackerOptions& options,
                         const TrackProgress& progress) {
  TrackResult result;
  const auto track_frame = [&](const cv::Mat& frame) {
    const double t = static_cast<double>(result.frames) / result.fps;
    if (const auto pair = detect_markers(frame, options)) {
      result.tips.push_back(tip_from_markers(*pair, t, options.mapping));
    } else {
      ++result.skipped;
    }
    ++result.frames;
    if (progress.on_frame) progress.on_frame(result.frames);
  };

  if (std::filesystem::is_directory(video_or_dir)) {
    std::vector<std::filesystem::path> images;
    for (const auto& entry : std::filesystem::directory_iterator(video_or_dir)) {
      if (entry.is_regular_file() && is_image_file(entry.path())) images.push_back(entry.path());
    }
    if (images.empty()) throw InputError(video_or_dir.string(), "", "expected a folder with image files");
    std::sort(images.begin(), images.end());
    result.fps = options.fps > 0.0 ? options.fps : kImageFolderFps;
    for (const auto& image : images) {
      const cv::Mat frame = cv::imread(image.string(), cv::IMREAD_COLOR);
      if (frame.empty()) throw InputError(image.string(), "", "expected an image OpenCV can read");
      track_frame(frame);
    }
    return result;
  }

  // A missing path is answered here: OpenCV would otherwise go on to probe cameras (gphoto2, USB) for it.
  if (!std::filesystem::is_regular_file(video_or_dir)) {
    throw InputError(video_or_dir.string(), "", "expected a video file or an image folder (no such file)");
  }
  cv::VideoCapture video(video_or_dir.string());
  if (!video.isOpened()) throw InputError(video_or_dir.string(), "", "expected a video file or an image folder");
  result.fps = options.fps > 0.0 ? options.fps : video.get(cv::CAP_PROP_FPS);
  if (!(result.fps > 0.0)) {
    throw InputError(video_or_dir.string(), "--fps", "expected a frame rate: the video does not state one");
  }
  cv::Mat frame;
  while (video.read(frame)) track_frame(frame);
  return result;
}

void write_track_csv(const TrackResult& result, const std::filesystem::path& path) {
  if (path.has_parent_path()) std::filesystem::create_directories(path.parent_path());
  std::ofstream out(path);
  if (!out) throw InputError(path.string(), "--out", "expected a writable file");
  out.precision(17);
  out << "t,x,y,ang\n";
  for (const auto& tip : result.tips) out << tip.time << ',' << tip.x << ',' << tip.y << ',' << tip.angle << '\n';
}

}  // namespace mcrsim::tracking
