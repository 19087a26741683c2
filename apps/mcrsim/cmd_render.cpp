// `mcrsim render`: top-view frames (or a video) of a finished run, with the two tip markers.
#include <fmt/format.h>

#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "cli_checks.hpp"
#include "commands.hpp"
#include "mcrsim/core/error.hpp"
#include "mcrsim/scene/environment.hpp"
#include "mcrsim/scene/scene.hpp"
#include "mcrsim/tracking/phantom_layer.hpp"
#include "mcrsim/tracking/top_view_renderer.hpp"

namespace mcrsim::app {
namespace {

struct RenderArgs {
  std::string run_dir;
  std::string out;
  std::string scene;
  std::vector<double> slice_height;
  double fps = 25.0;
  double scale = 4905.0;
  std::string size = "1000x1000";
  std::vector<double> origin;
  double outer_diameter = 1.0e-3;
  double marker_diameter = 2.0e-3;
  double marker_spacing = 10.0e-3;
};

cv::Size parse_size(const std::string& text) {
  int w = 0, h = 0;
  char x = 0;
  char rest = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &w, &x, &h, &rest) != 3 || (x != 'x' && x != 'X') || w < 16 || h < 16 ||
      w > 16384 || h > 16384) {
    throw InputError("command line", "--size", "expected WxH in pixels, 16 .. 16384 each, got '" + text + "'");
  }
  return {w, h};
}

int run_render(const RenderArgs& args) {
  using namespace mcrsim::tracking;
  const RunRecording run = read_run(args.run_dir);
  RenderOptions options;
  options.size = parse_size(args.size);
  options.mapping.scale = args.scale;
  options.mapping.origin_px = args.origin.empty() ? cv::Point2d(0.5 * options.size.width, 0.5 * options.size.height)
                                                  : cv::Point2d(args.origin[0], args.origin[1]);
  options.style.outer_diameter = args.outer_diameter;
  options.style.marker_diameter = args.marker_diameter;
  options.style.marker_spacing = args.marker_spacing;
  std::string phantom;
  if (!args.scene.empty()) {
    const Scene scene = load_scene(args.scene);
    // The cut is at the instrument's height: its tip at the first recorded step, unless given.
    const double height = args.slice_height.empty() ? run.steps.front().tip_position.z() : args.slice_height[0];
    auto layer = std::make_shared<PhantomLayer>();
    layer->section = slice_mesh(environment_mesh(scene), height);
    if (layer->section.empty() && !scene.environment.empty()) {
      throw InputError(args.scene, "environment",
                       fmt::format("expected walls that cross the plane z = {} m (set --slice-height)", height));
    }
    phantom = fmt::format(", phantom cut at z = {:.4g} m ({} wall segments)", height, layer->section.segments.size());
    options.background_layer = [layer](cv::Mat& frame, const PixelMapping& mapping) { layer->draw(frame, mapping); };
  } else if (!args.slice_height.empty()) {
    throw InputError("command line", "--slice-height", "expected --scene too (the walls to cut)");
  }
  const std::size_t frames = render_run(run, options, args.fps, args.out);
  std::cout << fmt::format("{} frames at {} fps ({} recorded steps{}) -> {}\n", frames, args.fps, run.steps.size(),
                           phantom, args.out)
            << fmt::format("track them with: mcrsim track {} --scale {} --origin {},{} --fps {}\n", args.out,
                           args.scale, options.mapping.origin_px.x, options.mapping.origin_px.y, args.fps);
  return 0;
}

Command add_render_command(CLI::App& parent) {
  auto* cmd = parent.add_subcommand("render",
                                    "Top-view frames of a run: phantom, instrument and tip markers (blue at the tip)");
  auto args = std::make_shared<RenderArgs>();
  cmd->add_option("RUN_DIR", args->run_dir, "output folder of `mcrsim run` (shapes.csv, tip.csv)")->required();
  cmd->add_option("--out", args->out, "folder of PNG frames, or a video file (.avi, .mp4, .mkv, .mov)")->required();
  cmd->add_option("--scene", args->scene, "scene of the run: its environment (meshes, anatomies) is drawn in grey");
  cmd->add_option("--slice-height", args->slice_height,
                  "Z, m: height at which the walls are cut (default: the tip's height at the first step)")
      ->expected(1)
      ->check(finite_range(-1e3, 1e3));
  cmd->add_option("--fps", args->fps, "frames per second")->capture_default_str()->check(positive());
  cmd->add_option("--scale", args->scale, "px per m")->capture_default_str()->check(positive());
  cmd->add_option("--size", args->size, "WxH, px")->capture_default_str();
  cmd->add_option("--origin", args->origin, "U,V: pixel of the phantom origin (default: the image centre)")
      ->delimiter(',')
      ->expected(2)
      ->check(finite_range(-1e6, 1e6));
  cmd->add_option("--diameter", args->outer_diameter, "instrument outer diameter, m")
      ->capture_default_str()
      ->check(positive());
  cmd->add_option("--marker-diameter", args->marker_diameter, "marker diameter, m")
      ->capture_default_str()
      ->check(positive());
  cmd->add_option("--marker-spacing", args->marker_spacing, "distance between the marker centres, m")
      ->capture_default_str()
      ->check(positive());
  return {cmd, [args]() { return run_render(*args); }};
}

}  // namespace

MCRSIM_REGISTER_COMMAND(80, add_render_command);

}  // namespace mcrsim::app
