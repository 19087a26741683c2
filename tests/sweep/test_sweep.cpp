// Design sweeps: the Cartesian product of --set values, serial and parallel runs identical bit for bit, and a
// sweep of the distal length that changes the physics as the closed form of a magnet-loaded cantilever says.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "mcrsim/core/error.hpp"
#include "mcrsim/sweep/sweep.hpp"
#include "sweep/sweep_fixtures.hpp"

namespace mcrsim {
namespace {

TEST(SweepParameter, ParsesValuesAndBracketedLists) {
  const SweepParameter p = parse_sweep_parameter("instrument.segments[1].length=0.014, 0.034,0.054");
  EXPECT_EQ(p.path, "instrument.segments[1].length");
  EXPECT_EQ(p.values, (std::vector<std::string>{"0.014", "0.034", "0.054"}));
  const SweepParameter f = parse_sweep_parameter("emns.field=[0,0.02,0],[0.02,0,0]");
  EXPECT_EQ(f.values, (std::vector<std::string>{"[0,0.02,0]", "[0.02,0,0]"}));
  for (const char* bad : {"length", "=1,2", "a=1,,2", "a=", "a=[1,2", "a=1,1", "a b=1"}) {
    EXPECT_THROW(parse_sweep_parameter(bad), InputError) << bad;
  }
}

TEST(SweepDesigns, CartesianProductWithReadableFolders) {
  const auto designs = sweep_designs({parse_sweep_parameter("instrument.segments[1].length=0.014,0.034"),
                                      parse_sweep_parameter("instrument.segments[1].young_modulus=21e6,170e6,40e6")});
  ASSERT_EQ(designs.size(), 6u);
  EXPECT_EQ(designs[0].folder, "segments1.length=0.014+segments1.young_modulus=21e6");
  EXPECT_EQ(designs[5].folder, "segments1.length=0.034+segments1.young_modulus=40e6");
  EXPECT_EQ(designs[4].overrides[0].value, "0.034");
  EXPECT_EQ(designs[4].overrides[1].value, "170e6");
  EXPECT_EQ(sweep_designs({parse_sweep_parameter("time_step=0.01")})[0].folder, "time_step=0.01");
  EXPECT_THROW(sweep_designs({}), InputError);
  EXPECT_THROW(sweep_designs({parse_sweep_parameter("a.b=1"), parse_sweep_parameter("a.b=2")}), InputError);
  // "[1, 2]" and "[1,2]" are different strings but would share a folder.
  EXPECT_THROW(sweep_designs({parse_sweep_parameter("a.b=[1, 2],[1,2]")}), InputError);
}

TEST(Sweep, AMissingKeyStopsTheSweepBeforeAnyRun) {
  const auto dir = test::fresh_dir("");
  const auto scene = test::write_file(dir / "scene.yaml", test::kCantileverScene);
  SweepOptions o{scene, {parse_sweep_parameter("instrument.segments[1].lenght=0.01,0.02")}, {}, {}, 2, dir / "out"};
  try {
    run_sweep(o);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "instrument.segments[1].lenght");
    EXPECT_NE(std::string(e.what()).find("did you mean"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
}

// A rotating field so that every design moves through a non-trivial transient.
TEST(Sweep, ParallelRunsEqualSerialRunsBitForBit) {
  const auto dir = test::fresh_dir("");
  const auto scene = test::write_file(dir / "scene.yaml", test::kCantileverScene);
  const auto inputs = test::write_file(
      dir / "inputs.csv", "t,bx,by,bz,insertion_speed\n0,0.02,0,0,0\n0.5,0,0.02,0,0\n1.0,-0.0141,0.0141,0,0\n");
  // Coarse distal elements keep the test quick under sanitizers.
  const std::vector<SweepParameter> parameters{parse_sweep_parameter("instrument.segments[1].length=0.014,0.034,0.054"),
                                               parse_sweep_parameter("instrument.segments[1].node_density=150")};
  SweepOptions serial{scene, parameters, inputs, 0.6, 1, dir / "serial"};
  SweepOptions parallel = serial;
  parallel.jobs = 3;
  parallel.out = dir / "parallel";
  std::size_t reported = 0;
  const auto a = run_sweep(serial);
  const auto b = run_sweep(parallel, [&](const SweepRow&, std::size_t done, std::size_t total) {
    EXPECT_EQ(total, 3u);
    EXPECT_EQ(done, ++reported);
  });
  EXPECT_EQ(reported, 3u);
  ASSERT_EQ(a.size(), 3u);
  ASSERT_EQ(b.size(), 3u);
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_TRUE(a[i].result.finished()) << a[i].result.error;
    EXPECT_EQ(a[i].result.steps, 30);
    EXPECT_EQ(a[i].design.folder, b[i].design.folder);
    for (const char* file : {"tip.csv", "shapes.csv", "inputs_applied.csv"}) {
      const std::string x = test::read_bytes(serial.out / a[i].design.folder / file);
      const std::string y = test::read_bytes(parallel.out / b[i].design.folder / file);
      EXPECT_GT(x.size(), 100u);
      EXPECT_TRUE(x == y) << a[i].design.folder << "/" << file << " differs between --jobs 1 and --jobs 3";
    }
    EXPECT_EQ(a[i].result.tip_position, b[i].result.tip_position);
  }
  // The designs really differ, so the comparison above compared different runs.
  EXPECT_GT((a[0].result.tip_position - a[2].result.tip_position).norm(), 1e-3);

  std::istringstream table(test::read_bytes(serial.out / "sweep.csv"));
  std::vector<std::vector<std::string>> cells;
  for (std::string line; std::getline(table, line);) {
    cells.emplace_back();
    std::stringstream s(line);
    for (std::string c; std::getline(s, c, ',');) cells.back().push_back(c);
  }
  ASSERT_EQ(cells.size(), 4u);
  ASSERT_GE(cells[2].size(), 20u);
  EXPECT_EQ(cells[0][0], "instrument.segments[1].length");
  EXPECT_EQ(cells[0][1], "instrument.segments[1].node_density");
  EXPECT_EQ(cells[0][3], "tip_x");
  EXPECT_EQ(cells[0][10], "tip_path_length");
  EXPECT_EQ(cells[2][0], "0.034");
  EXPECT_EQ(cells[2][2], "finished");
  EXPECT_NEAR(std::stod(cells[2][3]), a[1].result.tip_position.x(), 1e-12);
  EXPECT_NEAR(std::stod(cells[2][10]), a[1].result.tip_path_length, 1e-12);
  EXPECT_EQ(cells[2][19], "segments1.length=0.034+segments1.node_density=150");
}

// Closed form: a uniform field b (along +y) on a tip dipole m puts a pure couple M = m b cos(theta) on a
// cantilever clamped along +x, so the bending moment is the same along the whole rod, each segment bends into
// a circular arc of curvature M / EI_k, and the tip angle solves theta = m b cos(theta) sum_k L_k / EI_k.
struct ArcReference {
  double angle;
  Eigen::Vector3d tip;
};

ArcReference magnet_cantilever(double distal_length) {
  const double pi = std::numbers::pi;
  const double area = pi / 4 * (1.33e-3 * 1.33e-3 - 0.86e-3 * 0.86e-3);
  const double moment = 1.45 * area * 4e-3 / (4e-7 * pi);
  const double second_moment = pi / 64 * (std::pow(1.0e-3, 4) - std::pow(0.8e-3, 4));
  const double b = 0.02;
  const double lengths[2] = {0.02, distal_length};
  const double stiffness[2] = {600e6 * second_moment, 40e6 * second_moment};
  const double compliance = lengths[0] / stiffness[0] + lengths[1] / stiffness[1];
  double theta = 0.5;
  for (int k = 0; k < 50; ++k) {
    theta -= (theta - moment * b * compliance * std::cos(theta)) / (1 + moment * b * compliance * std::sin(theta));
  }
  const double couple = moment * b * std::cos(theta);
  Eigen::Vector3d tip = Eigen::Vector3d::Zero();
  double heading = 0.0;
  for (int k = 0; k < 2; ++k) {
    const double kappa = couple / stiffness[k];
    const double turned = kappa * lengths[k];
    tip += Eigen::Vector3d(std::sin(heading + turned) - std::sin(heading),
                           std::cos(heading) - std::cos(heading + turned), 0) /
           kappa;
    heading += turned;
  }
  return {theta, tip};
}

TEST(Sweep, LongerSoftDistalSegmentDeflectsAsTheClosedFormSays) {
  const auto dir = test::fresh_dir("");
  const auto scene = test::write_file(dir / "scene.yaml", test::kCantileverScene);
  // 1.2 s: the damped rod has settled to 1e-9 m by 1 s.
  SweepOptions o{scene,      {parse_sweep_parameter("instrument.segments[1].length=0.014,0.034,0.054")}, {}, 1.2, 2,
                 dir / "out"};
  const auto rows = run_sweep(o);
  ASSERT_EQ(rows.size(), 3u);
  double previous = 0.0;
  for (const SweepRow& row : rows) {
    ASSERT_TRUE(row.result.finished()) << row.result.error;
    const double length = std::stod(row.design.overrides[0].value);
    const ArcReference ref = magnet_cantilever(length);
    const Eigen::Vector3d d = row.result.tip_direction;
    const double angle = std::atan2(d.y(), d.x());
    EXPECT_NEAR(angle, ref.angle, 1e-6) << row.design.folder;
    // The node positions carry the elements' second-order error: 30 um at 2.5 mm distal elements (8 um at
    // 1.25 mm, 2 um at 0.63 mm), below 0.1 % of the instrument's length.
    EXPECT_LT((row.result.tip_position - ref.tip).norm(), 1e-3 * (0.02 + length)) << row.design.folder;
    EXPECT_GT(angle, previous + 0.1);  // the design change matters: 0.73, 1.08, 1.22 rad
    previous = angle;
  }
}

TEST(Sweep, PlotsTheDesignsSideBySide) {
  const auto dir = test::fresh_dir("");
  const auto scene = test::write_file(dir / "scene.yaml", test::kCantileverScene);
  SweepOptions o{scene,      {parse_sweep_parameter("instrument.segments[1].young_modulus=40e6,170e6")}, {}, 0.1, 2,
                 dir / "out"};
  run_sweep(o);
  const std::string why = plot_sweep(o.out);
  if (why.find("matplotlib") != std::string::npos || why.find("cannot run") != std::string::npos) {
    GTEST_SKIP() << "no plotting: " << why;
  }
  EXPECT_EQ(why, "");
  EXPECT_GT(std::filesystem::file_size(o.out / "sweep.png"), 10000u);
}

}  // namespace
}  // namespace mcrsim
