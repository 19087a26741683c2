// `mcrsim track`: the two-colour tip tracker, from a video or an image folder to t,x,y,ang.
#include <fmt/format.h>

#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "cli_checks.hpp"
#include "commands.hpp"
#include "mcrsim/core/error.hpp"
#include "mcrsim/tracking/marker_tracker.hpp"

namespace mcrsim::app {
namespace {

struct TrackArgs {
  std::string source;
  std::string out;
  std::vector<int> crop;
  std::vector<double> green;
  std::vector<double> blue;
  double scale = 4905.0;
  std::vector<double> origin;
  double fps = 0.0;
  std::vector<double> pair_distance;
};

tracking::HsvRange hsv_range(const std::vector<double>& v, const tracking::HsvRange& fallback, const char* key) {
  if (v.empty()) return fallback;
  for (std::size_t i = 0; i < 6; ++i) {
    const double max = (i % 3 == 0) ? 180.0 : 255.0;
    if (v[i] < 0.0 || v[i] > max) {
      throw InputError("command line", key, "expected H 0..180, S and V 0..255 (OpenCV's 8-bit HSV)");
    }
  }
  return {{v[0], v[1], v[2]}, {v[3], v[4], v[5]}};
}

int run_track(const TrackArgs& args) {
  using namespace mcrsim::tracking;
  TrackerOptions options;
  if (!args.crop.empty()) {
    if (args.crop[2] <= 0 || args.crop[3] <= 0) {
      throw InputError("command line", "--crop", "expected X,Y,W,H with a positive width and height");
    }
    options.crop = cv::Rect(args.crop[0], args.crop[1], args.crop[2], args.crop[3]);
  }
  options.green = hsv_range(args.green, options.green, "--green-hsv");
  options.blue = hsv_range(args.blue, options.blue, "--blue-hsv");
  options.mapping.scale = args.scale;
  if (!args.origin.empty()) options.mapping.origin_px = {args.origin[0], args.origin[1]};
  options.fps = args.fps;
  if (!args.pair_distance.empty()) {
    if (!(0.0 <= args.pair_distance[0] && args.pair_distance[0] < args.pair_distance[1])) {
      throw InputError("command line", "--pair-distance", "expected MIN,MAX in metres with 0 <= MIN < MAX");
    }
    options.min_pair_distance = args.pair_distance[0];
    options.max_pair_distance = args.pair_distance[1];
  }
  const TrackResult result = track_source(args.source, options);
  write_track_csv(result, args.out);
  std::cout << fmt::format("{} frames at {} fps: {} tracked, {} skipped without a marker pair -> {}\n", result.frames,
                           result.fps, result.tips.size(), result.skipped, args.out);
  return 0;
}

Command add_track_command(CLI::App& parent) {
  auto* cmd = parent.add_subcommand("track", "Track the green/blue tip markers in a video or an image folder");
  auto args = std::make_shared<TrackArgs>();
  cmd->add_option("VIDEO_OR_DIR", args->source, "video file, or a folder of images in name order")->required();
  cmd->add_option("--out", args->out, "tracked tip, t,x,y,ang")->required();
  cmd->add_option("--crop", args->crop, "X,Y,W,H: search region, px")
      ->delimiter(',')
      ->expected(4)
      ->check(CLI::Range(0, 1000000));
  cmd->add_option("--green-hsv", args->green, "Hlo,Slo,Vlo,Hhi,Shi,Vhi (default 40,80,60,85,255,255)")
      ->delimiter(',')
      ->expected(6)
      ->check(finite_range(0.0, 255.0));
  cmd->add_option("--blue-hsv", args->blue, "Hlo,Slo,Vlo,Hhi,Shi,Vhi (default 100,80,60,135,255,255)")
      ->delimiter(',')
      ->expected(6)
      ->check(finite_range(0.0, 255.0));
  cmd->add_option("--scale", args->scale, "px per m")->capture_default_str()->check(positive());
  cmd->add_option("--origin", args->origin, "U,V: full-frame pixel of the phantom origin (default 500,500)")
      ->delimiter(',')
      ->expected(2)
      ->check(finite_range(-1e6, 1e6));
  cmd->add_option("--fps", args->fps, "frame rate (default: the video's; image folders 25)")->check(positive());
  cmd->add_option("--pair-distance", args->pair_distance,
                  "MIN,MAX distance between the markers, m (default 0.005,0.02)")
      ->delimiter(',')
      ->expected(2)
      ->check(positive(1.0));
  return {cmd, [args]() { return run_track(*args); }};
}

}  // namespace

MCRSIM_REGISTER_COMMAND(81, add_track_command);

}  // namespace mcrsim::app
