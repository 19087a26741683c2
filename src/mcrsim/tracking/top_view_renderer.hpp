#pragma once
// Top-view frames of a run, like the camera above the paper's planar phantoms: a background, the
// instrument drawn as the polyline of its node positions with its outer diameter, and two coloured
// markers at the tip for the tracker. The blue marker is the tip-most one, centred on the tip; the green
// one sits `marker_spacing` behind it along the tip direction (both ride on the rigid tip magnet, so the
// line between them is the tip direction). This is the reference tracker's convention too: its
// direction points from green to blue and its tip is the blue marker.
//
// The phantom is drawn through RenderOptions::background_layer, which runs after the background fill and
// before the instrument: PhantomLayer (phantom_layer.hpp) fills the walls' cross-section at the
// instrument's height in a neutral grey.
#include <filesystem>
#include <functional>
#include <opencv2/core.hpp>
#include <string>

#include "mcrsim/tracking/pixel_mapping.hpp"
#include "mcrsim/tracking/run_recording.hpp"

namespace mcrsim::tracking {

struct RenderStyle {
  cv::Scalar background{235, 240, 245};  // BGR: light grey, low saturation
  cv::Scalar instrument{60, 60, 60};     // dark grey
  cv::Scalar green_marker{0, 200, 0};
  cv::Scalar blue_marker{220, 0, 0};
  double outer_diameter = 1.0e-3;   // m, the instrument's line width
  double marker_diameter = 2.0e-3;  // m
  double marker_spacing = 10.0e-3;  // m, between the marker centres
};

struct RenderOptions {
  PixelMapping mapping;
  cv::Size size{1000, 1000};
  RenderStyle style;
  // Hook for the phantom (obstacles, vessel walls): draws onto the frame in pixels of `mapping`.
  std::function<void(cv::Mat& frame, const PixelMapping& mapping)> background_layer;
};

// One BGR frame of `shape` (z is ignored: a view along -z).
cv::Mat render_top_view(const InstrumentShape& shape, const RenderOptions& options);

// Frame k shows the recorded step nearest to t = k / fps, for k = 0 .. floor(t_last · fps), as a camera
// started with the run would. `out` ending in .avi, .mp4, .mkv or .mov is written as a video (lossy
// codecs shift colours; prefer frames for tracking tests), anything else is a folder of
// frame_NNNNNN.png. Returns the number of frames; InputError for an output that cannot be written.
struct RenderProgress {
  std::function<void(std::size_t frame, std::size_t frames)> on_frame;
};
std::size_t render_run(const RunRecording& run, const RenderOptions& options, double fps,
                       const std::filesystem::path& out, const RenderProgress& progress = {});

bool is_video_path(const std::filesystem::path& path);

}  // namespace mcrsim::tracking
