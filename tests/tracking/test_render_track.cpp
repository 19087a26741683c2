// Render a synthetic planar run whose tip moves along a known path and turns, track the frames, and
// recover the tip within 1 px and 2 degrees.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "mcrsim/core/error.hpp"
#include "mcrsim/tracking/marker_tracker.hpp"
#include "mcrsim/tracking/top_view_renderer.hpp"

namespace mcrsim::tracking {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

constexpr double kFps = 25.0;
constexpr int kSteps = 26;       // t = 0 .. 1 s
constexpr int kNodes = 21;
constexpr double kLength = 0.06;  // m

// At time t the instrument is a circular arc of length L and curvature kappa(t) = 5 + 25 t (1/m) whose base
// slides along x at 20 mm/s; the heading along the arc is kappa·s from +y towards +x, so the tip turns
// from 0.3 to 1.8 rad while it moves.
struct ArcPose {
  Eigen::Vector2d position;
  double angle;  // heading from +y towards +x
};
ArcPose arc_point(double t, double s) {
  const double kappa = 5.0 + 25.0 * t;
  const Eigen::Vector2d base(-0.03 + 0.02 * t, -0.04);
  return {base + Eigen::Vector2d((1.0 - std::cos(kappa * s)) / kappa, std::sin(kappa * s) / kappa), kappa * s};
}

// Quaternion whose local x axis is (sin a, cos a, 0): a rotation by pi/2 - a about z.
Eigen::Quaterniond heading_quaternion(double a) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(std::numbers::pi / 2 - a, Eigen::Vector3d::UnitZ()));
}

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("mcrsim_tracking_" + std::to_string(::getpid())) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

void write_run(const fs::path& dir) {
  std::ofstream shapes(dir / "shapes.csv");
  std::ofstream tip(dir / "tip.csv");
  shapes.precision(17);
  tip.precision(17);
  shapes << "step,t,node,x,y,z,qx,qy,qz,qw\n";
  tip << "t,x,y,z,qx,qy,qz,qw\n";
  for (int k = 0; k < kSteps; ++k) {
    const double t = k / kFps;
    for (int i = 0; i < kNodes; ++i) {
      const ArcPose p = arc_point(t, kLength * i / (kNodes - 1));
      const Eigen::Quaterniond q = heading_quaternion(p.angle);
      shapes << k << ',' << t << ',' << i << ',' << p.position.x() << ',' << p.position.y() << ",0," << q.x()
             << ',' << q.y() << ',' << q.z() << ',' << q.w() << '\n';
    }
    const ArcPose end = arc_point(t, kLength);
    const Eigen::Quaterniond q = heading_quaternion(end.angle);
    tip << t << ',' << end.position.x() << ',' << end.position.y() << ",0," << q.x() << ',' << q.y() << ','
        << q.z() << ',' << q.w() << '\n';
  }
}

TEST(PixelMapping, RoundTripsAndFlipsY) {
  PixelMapping map;
  map.scale = 1000.0;
  map.origin_px = {320.0, 240.0};
  const cv::Point2d px = map.to_pixel({0.01, 0.02});
  EXPECT_DOUBLE_EQ(px.x, 330.0);
  EXPECT_DOUBLE_EQ(px.y, 220.0);  // y up in the phantom is v up in the image
  const Eigen::Vector2d back = map.to_phantom(px);
  EXPECT_NEAR(back.x(), 0.01, 1e-15);
  EXPECT_NEAR(back.y(), 0.02, 1e-15);
}

TEST(RenderTrack, RecoversTheSimulatedTipWithinOnePixelAndTwoDegrees) {
  const fs::path run_dir = scratch("run");
  write_run(run_dir);
  const RunRecording run = read_run(run_dir);
  ASSERT_EQ(run.steps.size(), static_cast<std::size_t>(kSteps));
  ASSERT_EQ(run.steps.front().nodes.size(), static_cast<std::size_t>(kNodes));

  RenderOptions render;
  render.size = {800, 600};
  render.mapping.scale = 4905.0;
  render.mapping.origin_px = {400.0, 300.0};
  const fs::path frames = run_dir / "frames";
  ASSERT_EQ(render_run(run, render, kFps, frames), static_cast<std::size_t>(kSteps));

  TrackerOptions track;
  track.mapping = render.mapping;
  track.fps = kFps;
  const TrackResult result = track_source(frames, track);
  EXPECT_EQ(result.frames, static_cast<std::size_t>(kSteps));
  EXPECT_EQ(result.skipped, 0u);
  ASSERT_EQ(result.tips.size(), static_cast<std::size_t>(kSteps));

  double worst_px = 0.0;
  double worst_deg = 0.0;
  for (int k = 0; k < kSteps; ++k) {
    const TrackedTip& tip = result.tips[static_cast<std::size_t>(k)];
    EXPECT_NEAR(tip.time, k / kFps, 1e-12);
    const ArcPose truth = arc_point(k / kFps, kLength);
    const double error_px = (Eigen::Vector2d(tip.x, tip.y) - truth.position).norm() * render.mapping.scale;
    const double error_deg = std::abs(std::remainder(tip.angle - truth.angle, 2 * std::numbers::pi)) * 180.0 /
                             std::numbers::pi;
    EXPECT_LT(error_px, 1.0) << "frame " << k;
    EXPECT_LT(error_deg, 2.0) << "frame " << k;
    worst_px = std::max(worst_px, error_px);
    worst_deg = std::max(worst_deg, error_deg);
  }
  RecordProperty("worst_position_error_px", std::to_string(worst_px));
  RecordProperty("worst_angle_error_deg", std::to_string(worst_deg));
  std::cout << "worst tip error: " << worst_px << " px, " << worst_deg << " deg\n";

  const fs::path csv = run_dir / "track.csv";
  write_track_csv(result, csv);
  std::ifstream in(csv);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, "t,x,y,ang");
}

TEST(RenderTrack, FramesWithoutMarkersAreSkippedAndCounted) {
  const fs::path run_dir = scratch("skip");
  write_run(run_dir);
  RenderOptions render;
  render.size = {800, 600};
  render.mapping.origin_px = {400.0, 300.0};
  const cv::Mat marked = render_top_view(read_run(run_dir).steps[5], render);
  const cv::Mat empty(render.size, CV_8UC3, render.style.background);
  const fs::path frames = run_dir / "frames";
  fs::create_directories(frames);
  cv::imwrite((frames / "a.png").string(), marked);
  cv::imwrite((frames / "b.png").string(), empty);
  cv::imwrite((frames / "c.png").string(), marked);
  TrackerOptions track;
  track.mapping = render.mapping;
  const TrackResult result = track_source(frames, track);
  EXPECT_EQ(result.frames, 3u);
  EXPECT_EQ(result.skipped, 1u);
  ASSERT_EQ(result.tips.size(), 2u);
  EXPECT_DOUBLE_EQ(result.tips[1].time, 2.0 / 25.0);  // frame times count the skipped frame
}

TEST(RenderTrack, PairsTooFarApartOrTooCloseAreRejected) {
  const fs::path run_dir = scratch("pairs");
  write_run(run_dir);
  RenderOptions render;
  render.size = {800, 600};
  render.mapping.origin_px = {400.0, 300.0};
  const RunRecording run = read_run(run_dir);
  const InstrumentShape& shape = run.steps[10];
  cv::Mat frame = render_top_view(shape, render);
  // A stray blue blob 40 mm from the markers must not pair with the green marker.
  const cv::Point2d stray = render.mapping.to_pixel(shape.tip_position.head<2>() + Eigen::Vector2d(0.04, 0.0));
  cv::circle(frame, stray, 6, render.style.blue_marker, cv::FILLED);
  TrackerOptions track;
  track.mapping = render.mapping;
  const auto pair = detect_markers(frame, track);
  ASSERT_TRUE(pair.has_value());
  const cv::Point2d tip_px = render.mapping.to_pixel(shape.tip_position.head<2>());
  EXPECT_LT(std::hypot(pair->blue_px.x - tip_px.x, pair->blue_px.y - tip_px.y), 1.0);
  // Markers 10 mm apart are rejected when the plausible range excludes 10 mm.
  track.min_pair_distance = 12e-3;
  EXPECT_FALSE(detect_markers(render_top_view(shape, render), track).has_value());
  track.min_pair_distance = 2e-3;
  track.max_pair_distance = 8e-3;
  EXPECT_FALSE(detect_markers(render_top_view(shape, render), track).has_value());
}

TEST(RenderTrack, CropRestrictsTheSearchButKeepsFullFramePixels) {
  const fs::path run_dir = scratch("crop");
  write_run(run_dir);
  RenderOptions render;
  render.size = {800, 600};
  render.mapping.origin_px = {400.0, 300.0};
  const RunRecording run = read_run(run_dir);
  const InstrumentShape& shape = run.steps[0];
  const cv::Mat frame = render_top_view(shape, render);
  const cv::Point2d tip_px = render.mapping.to_pixel(shape.tip_position.head<2>());
  TrackerOptions track;
  track.mapping = render.mapping;
  track.crop = cv::Rect(static_cast<int>(tip_px.x) - 100, static_cast<int>(tip_px.y) - 100, 200, 200);
  const auto pair = detect_markers(frame, track);
  ASSERT_TRUE(pair.has_value());
  EXPECT_LT(std::hypot(pair->blue_px.x - tip_px.x, pair->blue_px.y - tip_px.y), 1.0);
  track.crop = cv::Rect(0, 0, 50, 50);  // a corner without markers
  EXPECT_FALSE(detect_markers(frame, track).has_value());
  track.crop = cv::Rect(5000, 5000, 10, 10);
  EXPECT_THROW(detect_markers(frame, track), InputError);
}

TEST(RunRecording, MalformedShapesNameTheLine) {
  const fs::path dir = scratch("bad");
  {
    std::ofstream shapes(dir / "shapes.csv");
    shapes << "step,t,node,x,y,z,qx,qy,qz,qw\n0,0,0,0,0,0,0,0,0,1\n0,0,1,0,x,0,0,0,0,1\n";
  }
  try {
    read_run(dir);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("shapes.csv: line 3, column 5 (y)"));
  }
  EXPECT_THROW(read_run(dir / "missing"), InputError);
}

}  // namespace
}  // namespace mcrsim::tracking
