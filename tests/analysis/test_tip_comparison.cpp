// The Table II procedure: synthetic cases with answers worked out by hand, then the paper's calibration
// experiment against its published numbers.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <sstream>

#include "mcrsim/analysis/tip_comparison.hpp"
#include "mcrsim/core/error.hpp"
#include "shared_data.hpp"

namespace mcrsim::analysis {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

TipSeries tracked(const std::vector<std::array<double, 4>>& rows) {
  std::ostringstream csv;
  csv.precision(17);
  csv << "t,x,y,ang\n";
  for (const auto& r : rows) csv << r[0] << ',' << r[1] << ',' << r[2] << ',' << r[3] << '\n';
  return parse_tip_series(csv.str(), "experiment.csv");
}

// Tip rows at angle `angle` from +y: local x = (sin angle, cos angle, 0), a rotation by pi/2 - angle about z.
TipSeries tip_csv(const std::vector<std::array<double, 4>>& rows) {
  std::ostringstream csv;
  csv.precision(17);
  csv << "t,x,y,z,qx,qy,qz,qw\n";
  for (const auto& r : rows) {
    const double half = 0.5 * (std::numbers::pi / 2 - r[3]);
    csv << r[0] << ',' << r[1] << ',' << r[2] << ",0,0,0," << std::sin(half) << ',' << std::cos(half) << '\n';
  }
  return parse_tip_series(csv.str(), "tip.csv");
}

TEST(TipComparison, ConstantOffsetGivesItsDistanceAndAngle) {
  std::vector<std::array<double, 4>> exp_rows, sim_rows;
  for (int i = 0; i <= 20; ++i) {
    const double t = 0.1 * i;
    exp_rows.push_back({t, 0.0, 0.0, 0.0});
    sim_rows.push_back({50.0 + t, 0.003, 0.004, 0.1});  // machine clock: shifted onto the window
  }
  CompareOptions options;
  options.window = Eigen::Vector2d(0.0, 2.0);
  const ComparisonResult r = compare_tip_series(tracked(exp_rows), tip_csv(sim_rows), options);
  ASSERT_EQ(r.bins.size(), 7u);  // [0, 0.3) ... [1.8, 2.1)
  EXPECT_NEAR(r.mean_position_error, 0.005, 1e-15);
  EXPECT_NEAR(r.mean_angle_error, 0.1, 1e-12);
}

TEST(TipComparison, FirstAndLastSamplesArePinnedToTheWindowEdges) {
  // Window [0.25, 0.65]: the first kept sample (0.31) counts as 0.25 (bin [0, 0.3)), the last (0.62)
  // as 0.65 (bin [0.6, 0.9)); 0.40 and 0.50 share [0.3, 0.6). The time column keeps its real values.
  const auto exp =
      tracked({{0.2, 9, 9, 0}, {0.31, 0, 0, 0}, {0.40, 0, 0, 0}, {0.50, 0, 0, 0}, {0.62, 0, 0, 0}, {0.7, 9, 9, 0}});
  const auto sim = tip_csv({{0.25, 0, 0, 0}, {0.45, 0, 0, 0}, {0.65, 0, 0, 0}});
  CompareOptions options;
  options.window = Eigen::Vector2d(0.25, 0.65);
  const ComparisonResult r = compare_tip_series(exp, sim, options);
  ASSERT_EQ(r.bins.size(), 3u);
  EXPECT_EQ(r.experiment_samples, 4u);
  EXPECT_DOUBLE_EQ(r.bins[0].experiment_time, 0.31);
  EXPECT_DOUBLE_EQ(r.bins[1].experiment_time, 0.45);
  EXPECT_DOUBLE_EQ(r.bins[2].experiment_time, 0.62);
  EXPECT_EQ(r.mean_position_error, 0.0);
}

TEST(TipComparison, SimShiftCropsTheSimulationLaterAndWaypointsUseItsClock) {
  // Experiment y = t at t = i/10, simulation y = t - 0.9 at t = j/10: with a 0.9 s lag (three bins) the
  // paired bins hold the same values. Pair k holds experiment i = 3k..3k+2 and simulation j = i + 9, so
  // its mean simulation time is 0.3k + 1.0; the last pair holds only t = 3.0 and 3.9.
  std::vector<std::array<double, 4>> exp_rows, sim_rows;
  for (int i = 0; i <= 30; ++i) exp_rows.push_back({i / 10.0, 0.0, i / 10.0, 0.0});
  for (int j = 0; j <= 40; ++j) sim_rows.push_back({j / 10.0, 0.0, j / 10.0 - 0.9, 0.0});
  CompareOptions options;
  options.window = Eigen::Vector2d(0.0, 3.0);
  options.sim_shift = 0.9;
  options.waypoint_times = {2.0, 3.46};
  const ComparisonResult r = compare_tip_series(tracked(exp_rows), tip_csv(sim_rows), options);
  ASSERT_EQ(r.bins.size(), 11u);
  EXPECT_NEAR(r.mean_position_error, 0.0, 1e-12);
  EXPECT_NEAR(r.bins[3].simulation_time, 1.9, 1e-12);
  EXPECT_NEAR(r.bins[3].experiment_time, 1.0, 1e-12);
  EXPECT_NEAR(r.bins[10].simulation_time, 3.9, 1e-12);
  ASSERT_EQ(r.waypoints.size(), 2u);
  EXPECT_EQ(r.waypoints[0].bin, 3u);  // 1.9 is nearer 2.0 than 2.2
  EXPECT_EQ(r.waypoints[1].bin, 8u);  // 3.4 is nearer 3.46 than 3.7
}

TEST(TipComparison, OffsetMovesTheExperiment) {
  const auto exp = tracked({{0.0, 0.01, 0.02, 0.0}, {0.2, 0.01, 0.02, 0.0}});
  const auto sim = tip_csv({{0.0, 0.0, 0.0, 0.0}, {0.2, 0.0, 0.0, 0.0}});
  CompareOptions options;
  options.experiment_offset = {-0.01, -0.02};
  const ComparisonResult r = compare_tip_series(exp, sim, options);
  ASSERT_EQ(r.bins.size(), 1u);
  EXPECT_NEAR(r.mean_position_error, 0.0, 1e-15);
}

TEST(TipComparison, AngleErrorIsTheAngleBetweenTheDirections) {
  // 179 deg and -179 deg point 2 deg apart.
  const auto exp = tracked({{0.0, 0, 0, -179 * kDeg}, {0.1, 0, 0, -179 * kDeg}});
  const auto sim = tip_csv({{0.0, 0, 0, 179 * kDeg}, {0.1, 0, 0, 179 * kDeg}});
  const ComparisonResult r = compare_tip_series(exp, sim, {});
  EXPECT_NEAR(r.mean_angle_error, 2 * kDeg, 1e-9);
}

TEST(TipComparison, EmptyBinsAreInterpolatedBeforePairing) {
  // The experiment has no frame in [0.3, 0.6): its x there is halfway between the neighbouring bins.
  const auto exp = tracked({{0.0, 0.0, 0, 0}, {0.1, 0.0, 0, 0}, {0.7, 0.002, 0, 0}, {0.8, 0.002, 0, 0}});
  const auto sim = tip_csv({{0.0, 0, 0, 0}, {0.4, 0, 0, 0}, {0.8, 0, 0, 0}});
  const ComparisonResult r = compare_tip_series(exp, sim, {});
  ASSERT_EQ(r.bins.size(), 3u);
  EXPECT_TRUE(r.bins[1].experiment_interpolated);
  EXPECT_FALSE(r.bins[1].simulation_interpolated);
  EXPECT_NEAR(r.bins[1].experiment.position.x(), 0.001, 1e-15);
  EXPECT_NEAR(r.bins[1].position_error, 0.001, 1e-15);
  EXPECT_NEAR(r.mean_position_error, 0.001, 1e-15);
}

TEST(TipComparison, WindowWithoutSamplesIsAnInputError) {
  const auto exp = tracked({{0.0, 0, 0, 0}, {0.1, 0, 0, 0}});
  CompareOptions options;
  options.window = Eigen::Vector2d(5.0, 6.0);
  try {
    compare_tip_series(exp, exp, options);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "experiment.csv");
    EXPECT_EQ(e.key(), "window");
  }
  options.window = Eigen::Vector2d(1.0, 0.0);
  EXPECT_THROW(compare_tip_series(exp, exp, options), InputError);
  CompareOptions bad_period;
  bad_period.resample_period = 0.0;
  EXPECT_THROW(compare_tip_series(exp, exp, bad_period), InputError);
}

// The paper's Table II, calibration row, from the published tracked experiment and reference simulation.
TEST(TipComparison, CalibrationExperimentReproducesTableII) {
  const std::filesystem::path dir = test::shared_dir() / "data/validation/calibration_9978";
  for (const char* name : {"experiment_tracked.csv", "sofa_simulated.csv"}) {
    if (!std::filesystem::exists(dir / name)) GTEST_SKIP() << "missing shared data file " << (dir / name);
  }
  CompareOptions options;
  options.window = Eigen::Vector2d(100.0, 121.0);
  options.sim_shift = 3.0;
  options.resample_period = 0.3;
  options.experiment_offset = {-0.001, -0.001};
  options.waypoint_times = {108.8, 115.9, 123.8};
  const ComparisonResult r = compare_tip_series(read_tip_series(dir / "experiment_tracked.csv"),
                                                read_tip_series(dir / "sofa_simulated.csv"), options);
  const auto round1 = [](double v) { return std::round(10.0 * v) / 10.0; };
  EXPECT_EQ(r.bins.size(), 71u);
  EXPECT_EQ(round1(r.mean_position_error * 1e3), 6.8);
  EXPECT_EQ(round1(r.mean_angle_error / kDeg), 7.0);
  const double table[3][2] = {{9.2, 19.5}, {1.9, 6.1}, {2.0, 3.6}};
  ASSERT_EQ(r.waypoints.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(round1(r.waypoints[i].position_error * 1e3), table[i][0]) << "way-point " << i + 1;
    EXPECT_EQ(round1(r.waypoints[i].angle_error / kDeg), table[i][1]) << "way-point " << i + 1;
  }
}

}  // namespace
}  // namespace mcrsim::analysis
