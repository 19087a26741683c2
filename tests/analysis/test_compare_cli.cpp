// `mcrsim compare` as a user runs it: its JSON must parse and equal the library's result, --plot must
// leave the paired data and the plots, and bad input must give exit status 2 with a clear message.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "../temp_folder.hpp"
#include "cli_runner.hpp"
#include "mcrsim/analysis/tip_comparison.hpp"
#include "shared_data.hpp"

namespace mcrsim::analysis {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

using RunResult = test::Result;

fs::path scratch(const std::string& name) { return test::fresh_folder("compare_cli/" + name); }

std::string slurp(const fs::path& path) {
  std::ifstream in(path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

RunResult run(const std::string& arguments, const fs::path& dir, const std::string& environment = "") {
  return test::run_cli(arguments, dir / "stderr.txt", environment);
}

// A small pair of files whose comparison is known: the simulation is 3 mm right of the experiment.
void write_small_case(const fs::path& dir) {
  std::ofstream exp(dir / "exp.csv");
  std::ofstream sim(dir / "tip.csv");
  exp << "t,x,y,ang\n";
  sim << "t,x,y,z,qx,qy,qz,qw\n";
  for (int i = 0; i <= 20; ++i) {
    exp << i / 10.0 << ",0," << i / 1000.0 << ",0\n";
    // q = (0, 0, sin 45deg, cos 45deg): local x along +y, angle 0.
    sim << i / 10.0 << ",0.003," << i / 1000.0 << ",0,0,0,0.70710678118654752,0.70710678118654752\n";
  }
}

TEST(CompareCli, JsonMatchesTheLibraryAndTableII) {
  const fs::path data = test::shared_dir() / "data/validation/calibration_9978";
  for (const char* name : {"experiment_tracked.csv", "sofa_simulated.csv"}) {
    if (!fs::exists(data / name)) GTEST_SKIP() << "missing shared data file " << (data / name);
  }
  const fs::path dir = scratch("json");
  const RunResult r = run("compare --experiment '" + (data / "experiment_tracked.csv").string() + "' --simulation '" +
                              (data / "sofa_simulated.csv").string() +
                              "' --window 100,121 --sim-shift 3 --resample 0.3 --offset -0.001,-0.001"
                              " --waypoints 108.8,115.9,123.8 --json",
                          dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json json = nlohmann::json::parse(r.out);

  CompareOptions options;
  options.window = Eigen::Vector2d(100.0, 121.0);
  options.sim_shift = 3.0;
  options.experiment_offset = {-0.001, -0.001};
  options.waypoint_times = {108.8, 115.9, 123.8};
  const nlohmann::json expected = to_json(compare_tip_series(read_tip_series(data / "experiment_tracked.csv"),
                                                             read_tip_series(data / "sofa_simulated.csv"), options));
  EXPECT_EQ(json, expected);

  const auto round1 = [](const nlohmann::json& v) { return std::round(10.0 * v.get<double>()) / 10.0; };
  EXPECT_EQ(json.at("bins").get<int>(), 71);
  EXPECT_EQ(round1(json.at("mean_position_error_mm")), 6.8);
  EXPECT_EQ(round1(json.at("mean_angle_error_deg")), 7.0);
  const auto& w = json.at("waypoints");
  ASSERT_EQ(w.size(), 3u);
  EXPECT_EQ(w[0].at("t").get<double>(), 108.8);
  EXPECT_EQ(round1(w[0].at("position_error_mm")), 9.2);
  EXPECT_EQ(round1(w[0].at("angle_error_deg")), 19.5);
  EXPECT_EQ(round1(w[1].at("position_error_mm")), 1.9);
  EXPECT_EQ(round1(w[1].at("angle_error_deg")), 6.1);
  EXPECT_EQ(round1(w[2].at("position_error_mm")), 2.0);
  EXPECT_EQ(round1(w[2].at("angle_error_deg")), 3.6);
}

TEST(CompareCli, PlotWritesPairedDataAndPictures) {
  const fs::path dir = scratch("plot");
  write_small_case(dir);
  const fs::path plots = dir / "plots";
  const RunResult r = run("compare --experiment '" + (dir / "exp.csv").string() + "' --simulation '" +
                              (dir / "tip.csv").string() + "' --waypoints 1.0 --json --plot '" + plots.string() + "'",
                          dir);
  ASSERT_TRUE(fs::exists(plots / "bins.csv"));
  ASSERT_TRUE(fs::exists(plots / "waypoints.csv"));
  if (r.status == 2 && r.err.find("matplotlib") != std::string::npos) {
    GTEST_SKIP() << "matplotlib is not installed here: " << r.err;
  }
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json json = nlohmann::json::parse(r.out);
  EXPECT_NEAR(json.at("mean_position_error_mm").get<double>(), 3.0, 1e-9);
  EXPECT_NEAR(json.at("mean_angle_error_deg").get<double>(), 0.0, 1e-9);
  for (const char* png : {"trajectory.png", "errors.png"}) {
    ASSERT_TRUE(fs::exists(plots / png)) << png;
    EXPECT_EQ(slurp(plots / png).substr(1, 3), "PNG") << png;
  }
  // One CSV row per bin: [0, 0.3) ... [1.8, 2.1).
  std::ifstream bins(plots / "bins.csv");
  std::string line;
  int rows = -1;
  while (std::getline(bins, line)) ++rows;
  EXPECT_EQ(rows, json.at("bins").get<int>());
  EXPECT_EQ(rows, 7);
}

TEST(CompareCli, MissingPythonSaysSoAndKeepsTheCsv) {
  const fs::path dir = scratch("nopython");
  write_small_case(dir);
  const RunResult r = run("compare --experiment '" + (dir / "exp.csv").string() + "' --simulation '" +
                              (dir / "tip.csv").string() + "' --plot '" + (dir / "plots").string() + "'",
                          dir, "MCRSIM_PYTHON=/nonexistent/python3");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("cannot run /nonexistent/python3"));
  EXPECT_THAT(r.err, HasSubstr("python3-matplotlib"));
  EXPECT_TRUE(fs::exists(dir / "plots" / "bins.csv"));
}

TEST(CompareCli, MalformedCsvIsExitStatusTwoNamingFileLineAndColumn) {
  const fs::path dir = scratch("malformed");
  write_small_case(dir);
  {
    std::ofstream bad(dir / "bad.csv");
    bad << "t,x,y,ang\n0,0,0,0\n0.1,0,zero,0\n";
  }
  const RunResult r =
      run("compare --experiment '" + (dir / "bad.csv").string() + "' --simulation '" + (dir / "tip.csv").string() + "'",
          dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("bad.csv: line 3, column 3 (y): expected a finite number, got 'zero'"));
}

}  // namespace
}  // namespace mcrsim::analysis
