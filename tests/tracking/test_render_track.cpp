// Render a synthetic planar run whose tip moves along a known path and turns, track the frames, and
// recover the tip within 1 px and 2 degrees.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <memory>
#include <utility>
#include <vector>

#include "../temp_folder.hpp"
#include "mcrsim/anatomy/anatomy.hpp"
#include "mcrsim/contact/mesh_io.hpp"
#include "mcrsim/core/error.hpp"
#include "mcrsim/tracking/marker_tracker.hpp"
#include "mcrsim/tracking/phantom_layer.hpp"
#include "mcrsim/tracking/top_view_renderer.hpp"
#include "shared_data.hpp"

namespace mcrsim::tracking {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

constexpr double kFps = 25.0;
constexpr int kSteps = 26;  // t = 0 .. 1 s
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

fs::path scratch(const std::string& name) { return test::fresh_folder("tracking/" + name); }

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
      shapes << k << ',' << t << ',' << i << ',' << p.position.x() << ',' << p.position.y() << ",0," << q.x() << ','
             << q.y() << ',' << q.z() << ',' << q.w() << '\n';
    }
    const ArcPose end = arc_point(t, kLength);
    const Eigen::Quaterniond q = heading_quaternion(end.angle);
    tip << t << ',' << end.position.x() << ',' << end.position.y() << ",0," << q.x() << ',' << q.y() << ',' << q.z()
        << ',' << q.w() << '\n';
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

struct TrackErrors {
  double worst_px = 0.0;
  double worst_deg = 0.0;
};

// Renders the arc run (with `render.background_layer`, if any), tracks the frames and compares every
// tracked tip with the run's.
TrackErrors render_and_track(const fs::path& run_dir, const RenderOptions& render) {
  const RunRecording run = read_run(run_dir);
  EXPECT_EQ(run.steps.size(), static_cast<std::size_t>(kSteps));
  EXPECT_EQ(run.steps.front().nodes.size(), static_cast<std::size_t>(kNodes));
  const fs::path frames = run_dir / "frames";
  EXPECT_EQ(render_run(run, render, kFps, frames), static_cast<std::size_t>(kSteps));

  TrackerOptions track;
  track.mapping = render.mapping;
  track.fps = kFps;
  const TrackResult result = track_source(frames, track);
  EXPECT_EQ(result.frames, static_cast<std::size_t>(kSteps));
  EXPECT_EQ(result.skipped, 0u);
  TrackErrors errors;
  if (result.tips.size() != static_cast<std::size_t>(kSteps)) {
    ADD_FAILURE() << result.tips.size() << " tips tracked";
    return errors;
  }
  for (int k = 0; k < kSteps; ++k) {
    const TrackedTip& tip = result.tips[static_cast<std::size_t>(k)];
    EXPECT_NEAR(tip.time, k / kFps, 1e-12);
    const ArcPose truth = arc_point(k / kFps, kLength);
    const double error_px = (Eigen::Vector2d(tip.x, tip.y) - truth.position).norm() * render.mapping.scale;
    const double error_deg =
        std::abs(std::remainder(tip.angle - truth.angle, 2 * std::numbers::pi)) * 180.0 / std::numbers::pi;
    EXPECT_LT(error_px, 1.0) << "frame " << k;
    EXPECT_LT(error_deg, 2.0) << "frame " << k;
    errors.worst_px = std::max(errors.worst_px, error_px);
    errors.worst_deg = std::max(errors.worst_deg, error_deg);
  }
  write_track_csv(result, run_dir / "track.csv");
  return errors;
}

RenderOptions arc_view() {
  RenderOptions render;
  render.size = {800, 600};
  render.mapping.scale = 4905.0;
  render.mapping.origin_px = {400.0, 300.0};
  return render;
}

TEST(RenderTrack, RecoversTheSimulatedTipWithinOnePixelAndTwoDegrees) {
  const fs::path run_dir = scratch("run");
  write_run(run_dir);
  const TrackErrors errors = render_and_track(run_dir, arc_view());
  RecordProperty("worst_position_error_px", std::to_string(errors.worst_px));
  RecordProperty("worst_angle_error_deg", std::to_string(errors.worst_deg));
  std::cout << "worst tip error: " << errors.worst_px << " px, " << errors.worst_deg << " deg\n";

  std::ifstream in(run_dir / "track.csv");
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, "t,x,y,ang");
}

// ---- the phantom in the picture ----

// The posts of the generated planar_freeform phantom (x, y, radius in mm; src/mcrsim/anatomy/anatomy.cpp).
struct Post {
  double x, y, r;
};
const std::vector<Post> kFreeformPosts{{-55, 35, 15}, {-50, -40, 18}, {-10, 5, 14}, {25, 55, 16}, {30, -45, 15},
                                       {65, 10, 13},  {-15, 70, 10},  {70, 70, 12}, {75, -75, 12}};

cv::Point pixel_of(const PixelMapping& map, double x_mm, double y_mm) {
  const cv::Point2d p = map.to_pixel(Eigen::Vector2d(x_mm, y_mm) * 1e-3);
  return {static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y))};
}

bool has_colour(const cv::Mat& frame, cv::Point px, const cv::Scalar& bgr) {
  const cv::Vec3b v = frame.at<cv::Vec3b>(px);
  return v[0] == bgr[0] && v[1] == bgr[1] && v[2] == bgr[2];
}

TEST(PhantomLayer, FreeformPostsAndPlateRimAreDrawnWhereTheMeshIs) {
  const anatomy::Anatomy phantom = anatomy::generate("planar_freeform");
  PhantomLayer layer;
  layer.section = slice_mesh(phantom.mesh, 0.0);
  ASSERT_FALSE(layer.section.empty());
  EXPECT_EQ(layer.section.far_field_solid, 1);  // a lumen mesh: outside the plate is wall

  RenderOptions render;  // 1000 x 1000 px at 4905 px/m: the whole 200 mm plate and a 2 mm rim
  render.mapping.origin_px = {500.0, 500.0};
  cv::Mat frame(render.size, CV_8UC3, render.style.background);
  layer.draw(frame, render.mapping);
  const cv::Scalar& wall = layer.colour;
  const cv::Scalar& free = render.style.background;
  double worst_edge_px = 0.0;
  for (const Post& post : kFreeformPosts) {
    EXPECT_TRUE(has_colour(frame, pixel_of(render.mapping, post.x, post.y), wall)) << post.x << "," << post.y;
    EXPECT_TRUE(layer.section.solid(Eigen::Vector2d(post.x, post.y) * 1e-3));
    // Along the row and the column through the centre, the wall ends at the post's radius.
    const cv::Point c = pixel_of(render.mapping, post.x, post.y);
    for (const cv::Point step : {cv::Point(1, 0), cv::Point(-1, 0), cv::Point(0, 1), cv::Point(0, -1)}) {
      int n = 0;
      while (has_colour(frame, c + (n + 1) * step, wall)) ++n;
      const double edge_px = n + 0.5;  // between the last wall pixel and the first free one
      worst_edge_px = std::max(worst_edge_px, std::abs(edge_px - post.r * 1e-3 * render.mapping.scale));
      EXPECT_TRUE(has_colour(frame, c + (n + 1) * step, free));
    }
  }
  EXPECT_LT(worst_edge_px, 1.0);
  std::cout << "post edges within " << worst_edge_px << " px of the radius\n";
  // Free: the entry, the goal and the passage between; wall: the plate's rim outside +-100 mm.
  for (const auto& [x, y] :
       {std::pair{-90.0, 0.0}, std::pair{85.0, -25.0}, std::pair{-5.0, -22.0}, std::pair{0.0, 95.0}}) {
    EXPECT_TRUE(has_colour(frame, pixel_of(render.mapping, x, y), free)) << x << "," << y;
  }
  for (const cv::Point corner : {cv::Point(2, 2), cv::Point(997, 500), cv::Point(500, 997)}) {
    EXPECT_TRUE(has_colour(frame, corner, wall)) << corner;
  }
  // The grey holds no hue: neither marker's segmentation sees it.
  cv::Mat hsv;
  cv::cvtColor(frame, hsv, cv::COLOR_BGR2HSV);
  TrackerOptions track;
  cv::Mat green, blue;
  cv::inRange(hsv, track.green.low, track.green.high, green);
  cv::inRange(hsv, track.blue.low, track.blue.high, blue);
  EXPECT_EQ(cv::countNonZero(green), 0);
  EXPECT_EQ(cv::countNonZero(blue), 0);
}

TEST(PhantomLayer, AClosedObstacleWithOutwardNormalsIsSolidInFreeSpace) {
  // A 20 mm cube centred on (10, -5, 0) mm, normals out of it (into the free space around it).
  TriangleMesh cube;
  for (int i = 0; i < 8; ++i) {
    cube.vertices.emplace_back(0.010 + ((i & 1) ? 0.01 : -0.01), -0.005 + ((i & 2) ? 0.01 : -0.01),
                               (i & 4) ? 0.01 : -0.01);
  }
  const int faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& f : faces) {
    cube.triangles.emplace_back(f[0], f[1], f[2]);
    cube.triangles.emplace_back(f[0], f[2], f[3]);
  }
  const MeshSection section = slice_mesh(cube, 0.0);
  EXPECT_EQ(section.segments.size(), 8u);
  EXPECT_EQ(section.far_field_solid, 0);
  EXPECT_TRUE(section.solid({0.010, -0.005}));
  EXPECT_TRUE(section.solid({0.0005, -0.0145}));
  EXPECT_FALSE(section.solid({-0.0005, -0.005}));
  EXPECT_FALSE(section.solid({0.05, 0.05}));
  EXPECT_TRUE(slice_mesh(cube, 0.02).empty());  // above it
}

TEST(PhantomLayer, TrackingRecoversTheTipOverTheFreeformPhantom) {
  const fs::path run_dir = scratch("phantom");
  write_run(run_dir);
  RenderOptions render = arc_view();
  auto layer = std::make_shared<PhantomLayer>();
  layer->section = slice_mesh(anatomy::generate("planar_freeform").mesh, 0.0);
  render.background_layer = [layer](cv::Mat& frame, const PixelMapping& map) { layer->draw(frame, map); };
  // The run's tip passes over the post at (-10, 5) mm: markers on the wall, on the free space and across
  // the edge.
  const RunRecording run = read_run(run_dir);
  int over_wall = 0;
  for (const auto& step : run.steps) over_wall += layer->section.solid(step.tip_position.head<2>()) ? 1 : 0;
  EXPECT_GT(over_wall, 2);
  EXPECT_LT(over_wall, kSteps - 2);
  const TrackErrors errors = render_and_track(run_dir, render);
  std::cout << "over the phantom (" << over_wall << " of " << kSteps << " tips on a post): worst tip error "
            << errors.worst_px << " px, " << errors.worst_deg << " deg\n";
}

TEST(PhantomLayer, SharedFreeformPhantomMeshIsDrawnAndTracked) {
  const fs::path file = test::shared_dir() / "data" / "meshes" / "flat_model_circles.stl";
  if (!fs::exists(file)) GTEST_SKIP() << "shared mesh not found: " << file;
  MeshPlacement placement;
  placement.scale = 1e-3;  // the file is in millimetres, its channel between z = 0 and 4 mm
  auto layer = std::make_shared<PhantomLayer>();
  layer->section = slice_mesh(load_mesh(file, placement).mesh, 0.002);
  ASSERT_FALSE(layer->section.empty());
  // Obstacle centres (the mean of their wall vertices) are wall; the reference simulator's entry point
  // (-40, 10) mm is free space (data/meshes/README.md).
  for (const auto& [x, y] : {std::pair{71.14, 30.11}, std::pair{46.18, 11.97}, std::pair{0.0, 32.49},
                             std::pair{-40.05, 57.99}, std::pair{23.38, -28.45}, std::pair{59.24, -41.3}}) {
    EXPECT_TRUE(layer->section.solid(Eigen::Vector2d(x, y) * 1e-3)) << x << "," << y;
  }
  EXPECT_FALSE(layer->section.solid(Eigen::Vector2d(-0.040, 0.010)));
  const fs::path run_dir = scratch("shared_phantom");
  write_run(run_dir);
  RenderOptions render = arc_view();
  render.background_layer = [layer](cv::Mat& frame, const PixelMapping& map) { layer->draw(frame, map); };
  const TrackErrors errors = render_and_track(run_dir, render);
  std::cout << "over the shared phantom: worst tip error " << errors.worst_px << " px, " << errors.worst_deg
            << " deg\n";
}

// A tip pointing along -y sits on the seam of `ang` (atan2 jumps from +180 to -180 degrees): the tracked
// angle stays in (-180, 180] and, wrapped, within 2 degrees of the truth on either side.
TEST(RenderTrack, TipAlongMinusYIsTrackedAcrossTheAngleSeam) {
  RenderOptions render = arc_view();
  TrackerOptions track;
  track.mapping = render.mapping;
  for (const double degrees : {179.0, 180.0, -179.0, -178.0}) {
    const double angle = degrees * std::numbers::pi / 180.0;
    InstrumentShape shape;
    shape.tip_position = {0.01, 0.02, 0.0};
    const Eigen::Vector3d direction(std::sin(angle), std::cos(angle), 0.0);
    shape.nodes = {shape.tip_position - 0.03 * direction, shape.tip_position};
    shape.tip_orientation = heading_quaternion(angle);
    const auto pair = detect_markers(render_top_view(shape, render), track);
    ASSERT_TRUE(pair.has_value()) << degrees;
    const TrackedTip tip = tip_from_markers(*pair, 0.0, track.mapping);
    EXPECT_GT(tip.angle, -std::numbers::pi) << degrees;
    EXPECT_LE(tip.angle, std::numbers::pi) << degrees;
    EXPECT_LT(std::abs(std::remainder(tip.angle - angle, 2.0 * std::numbers::pi)) * 180.0 / std::numbers::pi, 2.0)
        << degrees;
  }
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
