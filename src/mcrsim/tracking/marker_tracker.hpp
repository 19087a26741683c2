#pragma once
// The paper's two-colour tip tracker: in each frame, segment the green and the blue tip markers in HSV,
// clean the masks morphologically, pair a green with a blue blob whose centres are a plausible distance
// apart, and report the tip (the blue, tip-most marker) and its direction (green -> blue) in the
// phantom's frame: y up, `ang` such that the tip direction is (sin ang, cos ang). Frames without a
// plausible pair are skipped and counted.
#include <cstddef>
#include <filesystem>
#include <functional>
#include <opencv2/core.hpp>
#include <optional>
#include <vector>

#include "mcrsim/tracking/pixel_mapping.hpp"

namespace mcrsim::tracking {

// Inclusive bounds in OpenCV's 8-bit HSV (H 0..180, S and V 0..255).
struct HsvRange {
  cv::Scalar low;
  cv::Scalar high;
};

struct TrackerOptions {
  std::optional<cv::Rect> crop;  // search region in full-frame pixels
  HsvRange green{{40, 80, 60}, {85, 255, 255}};
  HsvRange blue{{100, 80, 60}, {135, 255, 255}};
  PixelMapping mapping;              // full-frame pixels <-> phantom frame
  double fps = 0.0;                  // frame rate; 0: the video's own (an image folder: 25)
  double min_pair_distance = 5e-3;   // m between the marker centres
  double max_pair_distance = 20e-3;  // m
  int min_blob_area = 4;             // px; smaller blobs are noise
  int cleaning_kernel = 3;           // px, the opening and closing structuring element
};

struct MarkerPair {
  cv::Point2d green_px;  // blob centroids, full-frame pixels
  cv::Point2d blue_px;
  double distance_px = 0.0;
};

// The best plausible marker pair of one BGR frame (the pair of largest blobs within the distance range).
std::optional<MarkerPair> detect_markers(const cv::Mat& frame_bgr, const TrackerOptions& options);

struct TrackedTip {
  double time = 0.0;  // s, frame index / fps
  double x = 0.0;     // m, phantom frame
  double y = 0.0;
  double angle = 0.0;  // rad from +y towards +x
};

TrackedTip tip_from_markers(const MarkerPair& pair, double time, const PixelMapping& mapping);

struct TrackResult {
  std::vector<TrackedTip> tips;
  std::size_t frames = 0;   // frames read
  std::size_t skipped = 0;  // frames without a marker pair
  double fps = 0.0;         // the frame rate used
};

struct TrackProgress {
  std::function<void(std::size_t frame)> on_frame;
};

// Tracks a video file, or a folder of images (.png, .jpg, .jpeg, .bmp, .tif, .tiff) taken in name order.
// InputError for a source that cannot be opened, a crop outside the frame, or a video without a frame
// rate when none is given.
TrackResult track_source(const std::filesystem::path& video_or_dir, const TrackerOptions& options,
                         const TrackProgress& progress = {});

// t,x,y,ang rows, the tracked format that `mcrsim compare` reads.
void write_track_csv(const TrackResult& result, const std::filesystem::path& path);

}  // namespace mcrsim::tracking
