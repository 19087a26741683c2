// `mcrsim render` then `mcrsim track` as a user chains them: the tracked file must give back the tip of
// the run within 1 px and 2 degrees, and bad options must give exit status 2.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "../temp_folder.hpp"
#include "mcrsim/analysis/tip_series.hpp"

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

fs::path scratch(const std::string& name) { return mcrsim::test::fresh_folder("tracking_cli/" + name); }

int run(const std::string& arguments, const fs::path& log) {
  const std::string command = "'" + std::string(MCRSIM_CLI) + "' " + arguments + " >'" + log.string() + "' 2>&1";
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string slurp(const fs::path& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// A straight 50 mm instrument whose tip at time t sits at (10 t, 20) mm pointing at 0.5 + t rad.
struct Tip {
  double x, y, angle;
};
Tip truth(double t) { return {0.01 * t, 0.02, 0.5 + t}; }

void write_run(const fs::path& dir) {
  std::ofstream shapes(dir / "shapes.csv");
  std::ofstream tip(dir / "tip.csv");
  shapes.precision(17);
  tip.precision(17);
  shapes << "step,t,node,x,y,z,qx,qy,qz,qw\n";
  tip << "t,x,y,z,qx,qy,qz,qw\n";
  for (int k = 0; k <= 10; ++k) {
    const double t = k / 10.0;
    const Tip p = truth(t);
    const double half = 0.5 * (std::numbers::pi / 2 - p.angle);
    const double qz = std::sin(half), qw = std::cos(half);
    for (int i = 0; i <= 10; ++i) {
      const double back = 0.05 * (10 - i) / 10.0;
      shapes << k << ',' << t << ',' << i << ',' << p.x - back * std::sin(p.angle) << ','
             << p.y - back * std::cos(p.angle) << ",0,0,0," << qz << ',' << qw << '\n';
    }
    tip << t << ',' << p.x << ',' << p.y << ",0,0,0," << qz << ',' << qw << '\n';
  }
}

TEST(RenderTrackCli, TrackedFileGivesBackTheTip) {
  const fs::path dir = scratch("chain");
  write_run(dir);
  ASSERT_EQ(run("render '" + dir.string() + "' --out '" + (dir / "frames").string() +
                    "' --fps 10 --size 640x480 --scale 4000 --origin 320,240",
                dir / "render.log"),
            0)
      << slurp(dir / "render.log");
  ASSERT_EQ(run("track '" + (dir / "frames").string() + "' --out '" + (dir / "track.csv").string() +
                    "' --fps 10 --scale 4000 --origin 320,240",
                dir / "track.log"),
            0)
      << slurp(dir / "track.log");
  EXPECT_THAT(slurp(dir / "track.log"), HasSubstr("11 tracked, 0 skipped"));
  const auto tracked = mcrsim::analysis::read_tip_series(dir / "track.csv");
  ASSERT_EQ(tracked.format, mcrsim::analysis::TipSeriesFormat::tracked);
  ASSERT_EQ(tracked.size(), 11);
  for (Eigen::Index k = 0; k < tracked.size(); ++k) {
    const auto row = tracked.samples.row(k);
    const Tip p = truth(row(0));
    EXPECT_NEAR(row(0), static_cast<double>(k) / 10.0, 1e-12);
    EXPECT_LT(std::hypot(row(1) - p.x, row(2) - p.y) * 4000.0, 1.0) << "frame " << k;
    EXPECT_LT(std::abs(row(3) - p.angle) * 180.0 / std::numbers::pi, 2.0) << "frame " << k;
  }
}

// A scene whose environment is the generated free-form phantom (posts through the 4 mm plate).
void write_phantom_scene(const fs::path& file) {
  std::ofstream scene(file);
  scene << R"(name: render-phantom
environment: [{anatomy: planar_freeform}]
instrument:
  base: {position: [0, 0, 0], orientation: [0, 0, 0, 1]}
  segments: [{length: 0.05, outer_diameter: 1.0e-3, inner_diameter: 0.8e-3, young_modulus: 40.0e6, elements: 5}]
)";
}

TEST(RenderTrackCli, SceneEnvironmentIsDrawnAndTheTipStillTracked) {
  const fs::path dir = scratch("phantom");
  write_run(dir);
  write_phantom_scene(dir / "scene.yaml");
  ASSERT_EQ(run("render '" + dir.string() + "' --scene '" + (dir / "scene.yaml").string() + "' --out '" +
                    (dir / "frames").string() + "' --fps 10 --size 640x480 --scale 4000 --origin 320,240",
                dir / "render.log"),
            0)
      << slurp(dir / "render.log");
  EXPECT_THAT(slurp(dir / "render.log"), HasSubstr("phantom cut at z = 0 m"));
  const cv::Mat frame = cv::imread((dir / "frames" / "frame_000000.png").string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(frame.empty());
  // The post at (-10, 5) mm, radius 14 mm: pixel (320 - 40, 240 - 20); free space at (-40, -15) mm.
  EXPECT_EQ(frame.at<cv::Vec3b>(220, 280), cv::Vec3b(170, 170, 170));
  EXPECT_EQ(frame.at<cv::Vec3b>(300, 160), cv::Vec3b(235, 240, 245));
  ASSERT_EQ(run("track '" + (dir / "frames").string() + "' --out '" + (dir / "track.csv").string() +
                    "' --fps 10 --scale 4000 --origin 320,240",
                dir / "track.log"),
            0)
      << slurp(dir / "track.log");
  const auto tracked = mcrsim::analysis::read_tip_series(dir / "track.csv");
  ASSERT_EQ(tracked.size(), 11);
  for (Eigen::Index k = 0; k < tracked.size(); ++k) {
    const auto row = tracked.samples.row(k);
    const Tip p = truth(row(0));
    EXPECT_LT(std::hypot(row(1) - p.x, row(2) - p.y) * 4000.0, 1.0) << "frame " << k;
    EXPECT_LT(std::abs(row(3) - p.angle) * 180.0 / std::numbers::pi, 2.0) << "frame " << k;
  }
  // A cut above the plate meets no wall; a cut height needs a scene.
  EXPECT_EQ(run("render '" + dir.string() + "' --scene '" + (dir / "scene.yaml").string() +
                    "' --slice-height 0.01 --out '" + (dir / "f2").string() + "'",
                dir / "high.log"),
            2);
  EXPECT_THAT(slurp(dir / "high.log"), HasSubstr("--slice-height"));
  EXPECT_EQ(
      run("render '" + dir.string() + "' --slice-height 0 --out '" + (dir / "f3").string() + "'", dir / "alone.log"),
      2);
  EXPECT_THAT(slurp(dir / "alone.log"), HasSubstr("expected --scene too"));
}

TEST(RenderTrackCli, BadOptionsAreExitStatusTwo) {
  const fs::path dir = scratch("bad");
  write_run(dir);
  EXPECT_EQ(run("render '" + dir.string() + "' --out '" + (dir / "f").string() + "' --size 640by480", dir / "a.log"),
            2);
  EXPECT_THAT(slurp(dir / "a.log"), HasSubstr("--size: expected WxH"));
  EXPECT_EQ(run("render '" + (dir / "none").string() + "' --out '" + (dir / "f").string() + "'", dir / "b.log"), 2);
  EXPECT_THAT(slurp(dir / "b.log"), HasSubstr("shapes.csv"));
  EXPECT_EQ(run("track '" + (dir / "none").string() + "' --out '" + (dir / "t.csv").string() + "'", dir / "c.log"), 2);
  EXPECT_EQ(
      run("track '" + dir.string() + "' --out '" + (dir / "t.csv").string() + "' --green-hsv 1,2,3", dir / "d.log"), 2);
}

}  // namespace
