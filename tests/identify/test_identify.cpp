// Parameter identification: a synthetic experiment made from a simulation with known moduli, seen through a
// 25 Hz camera with tracking noise, must give those moduli back from a start 50 % off; bad options must be
// rejected with an InputError that names them.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "../temp_folder.hpp"
#include "mcrsim/core/error.hpp"
#include "mcrsim/identify/identify.hpp"

namespace mcrsim::analysis {
namespace {

using ::testing::HasSubstr;

constexpr double kProximalModulus = 600e6;  // Table I, validation instrument
constexpr double kDistalModulus = 40e6;
#ifdef MCRSIM_SANITIZED
// Under AddressSanitizer every step costs about ten times more: the same scenario, half as long.
constexpr double kDuration = 4.0;  // s
#else
constexpr double kDuration = 8.0;  // s
#endif
// Frames of a 25 Hz camera over the run, both ends included, and its 0.3 s Table II bins.
const long kFrames = std::lround(25.0 * kDuration) + 1;
const auto kBins = static_cast<std::size_t>(std::floor(kDuration / 0.3)) + 1;

// The paper's planar calibration: the validation instrument (Table I: OD 1.0, ID 0.8 mm, 110 mm distal,
// three ring magnets) on a 100 mm stiff proximal part (so that a run stays short), pushed by the advancer
// from the entry of the generated planar_calibration phantom (200 x 200 x 4 mm plate, entry at
// (-90, 0, 0) mm heading +x, 10 mm inside its wall) while the field steers the tip in the plate's plane.
// 140 mm are inserted at the start (the tip 50 mm past the workspace centre p0, 30 mm of the proximal part
// inside), 40 mm more follow. As in the reference simulator's planar scenes, the instrument stays at the
// channel's mid-height (no gravity). The proximal elements (7 mm) are shorter than the 10 mm between
// the entry and the wall, so that the element straddling the entry never reaches into the wall.
const char* const kScene = R"(
name: identify-planar-calibration
time_step: 0.04
emns: {type: uniform, field: [0.02, 0.0, 0.0]}
solver: {newton_tolerance: 1.0e-9}
contact: {friction: 0.01}
task: {anatomy: planar_calibration, target: p0}
instrument:
  insertion: 0.14
  damping: {rayleigh_stiffness: 0.01}
  segments:
    - {length: 0.10, outer_diameter: 1.0e-3, inner_diameter: 0.8e-3, young_modulus: 600e6, elements: 14}
    - {length: 0.11, outer_diameter: 1.0e-3, inner_diameter: 0.8e-3, young_modulus: 40e6, elements: 7}
  magnets:
    - {at: 0.0,   length: 4e-3, outer_diameter: 1.33e-3, inner_diameter: 0.86e-3, remanence: 1.45}
    - {at: 0.035, length: 4e-3, outer_diameter: 1.33e-3, inner_diameter: 0.86e-3, remanence: 1.45}
    - {at: 0.07,  length: 4e-3, outer_diameter: 1.33e-3, inner_diameter: 0.86e-3, remanence: 1.45}
)";

SceneSource scene_source() { return SceneSource::from_yaml(kScene, "identify-planar-calibration.yaml", "."); }

// The calibration sequence, written as an inputs file (t,bx,by,bz,insertion_speed): a 20 mT field in the
// plate's plane that steers from +x to 60 degrees on one side, through +x to 60 degrees on the other and
// back (one sine period over the run), while the advancer pushes over the first quarter (a 1 - cos speed
// profile, 40 mm in all). The tip sweeps about +-75 mm across the plate,
// clear of its side walls.
constexpr double kField = 0.005;                        // T
constexpr double kSteerAngle = std::numbers::pi / 2.0;  // rad

InputSchedule calibration_inputs() {
  const std::filesystem::path file = test::temp_file("identify_inputs.csv");
  {
    std::ofstream csv(file);
    csv.precision(17);
    csv << "t,bx,by,bz,insertion_speed\n";
    const double push = 0.25 * kDuration;
    const double length = 0.04;  // m
    for (int k = 0; k <= 80; ++k) {
      const double t = kDuration * k / 80.0;
      const double angle = kSteerAngle * std::sin(2.0 * std::numbers::pi * t / kDuration);
      const double speed = t < push ? (length / push) * (1.0 - std::cos(2.0 * std::numbers::pi * t / push)) : 0.0;
      csv << t << ',' << kField * std::cos(angle) << ',' << kField * std::sin(angle) << ",0," << speed << '\n';
    }
  }
  InputSchedule inputs = InputSchedule::load(file);
  std::filesystem::remove(file);
  return inputs;
}

// The tracked file a camera at 25 Hz would give: the simulated tip interpolated at the frame times, with
// 0.5 mm of position noise per axis and 2 degrees of angle noise (fixed seed), as t,x,y,ang text.
std::string camera_track(const TipSeries& truth) {
  std::mt19937 random(20260412);
  std::normal_distribution<double> position_noise(0.0, 0.5e-3);
  std::normal_distribution<double> angle_noise(0.0, 2.0 * std::numbers::pi / 180.0);
  std::ostringstream csv;
  csv.precision(10);
  csv << "t,x,y,ang\n";
  const Eigen::MatrixXd& s = truth.samples;
  const double last = s(s.rows() - 1, tip_column::time);
  for (int frame = 0; 0.04 * frame <= last + 1e-12; ++frame) {
    const double t = 0.04 * frame;
    Eigen::Index i = 0;
    while (i + 2 < s.rows() && s(i + 1, tip_column::time) <= t) ++i;
    const double w = std::clamp((t - s(i, 0)) / (s(i + 1, 0) - s(i, 0)), 0.0, 1.0);
    const Eigen::RowVectorXd row = (1.0 - w) * s.row(i) + w * s.row(i + 1);
    const PlanarTipPose pose = planar_pose(TipSeriesFormat::mcrsim_tip, row);
    csv << t << "," << pose.position.x() + position_noise(random) << "," << pose.position.y() + position_noise(random)
        << "," << pose.angle + angle_noise(random) << "\n";
  }
  return csv.str();
}

IdentifyOptions moduli_fit(const Scene& scene, double proximal_start, double distal_start) {
  IdentifyOptions options;
  const auto parameters = parse_fit_parameters("segments[0].young_modulus,segments[1].young_modulus", scene, "--fit");
  options.parameters.push_back({parameters[0], proximal_start, 1e6, 1e11});
  options.parameters.push_back({parameters[1], distal_start, 1e5, 1e10});
  // Weights the inverse variances of the tracking noise, (0.5 mm)^-2 and (2 deg)^-2: the angle, 16 times
  // noisier in these units, must not drown the position's information about the moduli.
  options.position_weight = 1.0 / (0.5 * 0.5);
  options.angle_weight = 1.0 / (2.0 * 2.0);
  options.jobs = 2;
  return options;
}

struct Experiment {
  InputSchedule inputs = calibration_inputs();
  TipSeries tracked;
};

const Experiment& experiment() {
  static const Experiment e = [] {
    Experiment x;
    const TipSeries truth = simulate_tip(scene_source().make(), x.inputs, kDuration);
    x.tracked = parse_tip_series(camera_track(truth), "camera.csv");
    return x;
  }();
  return e;
}

TEST(Identify, RecoversBothModuliFromAStartHalfOff) {
  const SceneSource scene = scene_source();
  const Experiment& e = experiment();
  ASSERT_EQ(e.tracked.size(), kFrames);
  // The field must bend the instrument well beyond the tracking noise, or the test proves nothing.
  const Eigen::VectorXd y = e.tracked.samples.col(tip_column::y);
  EXPECT_GT(y.maxCoeff() - y.minCoeff(), 0.05);

  IdentifyOptions options = moduli_fit(scene.prototype(), 0.5 * kProximalModulus, 1.5 * kDistalModulus);
  std::vector<IdentifyProgress> progress;
  options.progress = [&](const IdentifyProgress& p) { progress.push_back(p); };
  const IdentifyResult result = identify(scene, e.inputs, e.tracked, options);

  ASSERT_EQ(result.parameters.size(), 2U);
  EXPECT_NEAR(result.parameters[0].value / kProximalModulus, 1.0, 0.03) << result.parameters[0].value;
  EXPECT_NEAR(result.parameters[1].value / kDistalModulus, 1.0, 0.03) << result.parameters[1].value;
  EXPECT_TRUE(result.converged) << result.termination;
  EXPECT_FALSE(result.parameters[0].at_bound);
  EXPECT_EQ(result.failed_simulations, 0);

  // The fit explains the experiment as well as the true parameters do (both see the same noise), and far
  // better than the start; what is left is the tracking noise averaged over each 0.3 s bin.
  const CandidateErrors truth =
      evaluate_candidate(scene, e.inputs, e.tracked, options, {kProximalModulus, kDistalModulus});
  EXPECT_LE(result.fit.objective, truth.objective * (1.0 + 1e-6));
  EXPECT_LT(result.fit.objective, 0.01 * result.start.objective);
  EXPECT_EQ(result.fit.bins, kBins);  // 0.3 s bins over the run, both ends included
  EXPECT_LT(result.fit.rms_position_error, 0.5e-3);

  // Progress: the start, then one report per iteration, the last at the fitted point.
  ASSERT_GE(progress.size(), 2U);
  EXPECT_EQ(progress.front().iteration, 0);
  EXPECT_DOUBLE_EQ(progress.front().values[0], 0.5 * kProximalModulus);
  EXPECT_NEAR(progress.back().values[1], result.parameters[1].value, 1e-9 * kDistalModulus);
  EXPECT_NEAR(progress.back().mean_position_error, result.fit.mean_position_error, 1e-12);

  std::printf(
      "identify: E_proximal %.4g (%.2f %%), E_distal %.4g (%.2f %%); errors %.3f mm, %.3f deg "
      "(truth %.3f mm, %.3f deg; start %.2f mm, %.2f deg); %d iterations, %ld simulations, %.2f s\n",
      result.parameters[0].value, 100.0 * (result.parameters[0].value / kProximalModulus - 1.0),
      result.parameters[1].value, 100.0 * (result.parameters[1].value / kDistalModulus - 1.0),
      1e3 * result.fit.mean_position_error, 180.0 / std::numbers::pi * result.fit.mean_angle_error,
      1e3 * truth.mean_position_error, 180.0 / std::numbers::pi * truth.mean_angle_error,
      1e3 * result.start.mean_position_error, 180.0 / std::numbers::pi * result.start.mean_angle_error,
      result.iterations, result.simulations, result.wall_time);
}

TEST(Identify, TheFitDoesNotDependOnTheNumberOfJobs) {
  const SceneSource scene = scene_source();
  const Experiment& e = experiment();
  IdentifyOptions options = moduli_fit(scene.prototype(), 0.5 * kProximalModulus, 1.5 * kDistalModulus);
  options.max_iterations = 2;
  options.compare.window = Eigen::Vector2d(0.0, 0.5 * kDuration);
  options.jobs = 1;
  const IdentifyResult serial = identify(scene, e.inputs, e.tracked, options);
  options.jobs = 3;
  const IdentifyResult parallel = identify(scene, e.inputs, e.tracked, options);
  EXPECT_EQ(serial.parameters[0].value, parallel.parameters[0].value);
  EXPECT_EQ(serial.parameters[1].value, parallel.parameters[1].value);
  EXPECT_EQ(serial.fit.objective, parallel.fit.objective);
  EXPECT_EQ(serial.simulations, parallel.simulations);
  EXPECT_EQ(parallel.jobs, 3);
}

TEST(Identify, StagesReportTheWholeWindow) {
  const SceneSource scene = scene_source();
  const Experiment& e = experiment();
  IdentifyOptions options = moduli_fit(scene.prototype(), 0.5 * kProximalModulus, 1.5 * kDistalModulus);
  options.stages = 2;
  std::vector<int> stages;
  options.progress = [&](const IdentifyProgress& p) { stages.push_back(p.stage); };
  const IdentifyResult result = identify(scene, e.inputs, e.tracked, options);
  EXPECT_NEAR(result.parameters[0].value / kProximalModulus, 1.0, 0.03);
  EXPECT_NEAR(result.parameters[1].value / kDistalModulus, 1.0, 0.03);
  EXPECT_EQ(result.parameters[0].start, 0.5 * kProximalModulus);
  EXPECT_EQ(result.fit.bins, kBins);    // the last stage's window is the whole record
  EXPECT_EQ(result.start.bins, kBins);  // and so are the start's errors
  ASSERT_FALSE(stages.empty());
  EXPECT_EQ(stages.front(), 1);
  EXPECT_EQ(stages.back(), 2);
}

// The tracked angle's seam: angles written on another branch (here all 360 degrees up, as a tracker that
// unwraps its angle might write them) describe the same directions, and the fit's objective, made of
// wrapped angle residuals, must not change.
TEST(Identify, TrackedAnglesOnAnotherBranchGiveTheSameObjective) {
  const SceneSource scene = scene_source();
  const Experiment& e = experiment();
  TipSeries shifted = e.tracked;
  shifted.samples.col(tip_column::tracked_angle).array() += 2.0 * std::numbers::pi;
  const IdentifyOptions options = moduli_fit(scene.prototype(), kProximalModulus, kDistalModulus);
  const std::vector<double> truth{kProximalModulus, kDistalModulus};
  const CandidateErrors plain = evaluate_candidate(scene, e.inputs, e.tracked, options, truth);
  const CandidateErrors other = evaluate_candidate(scene, e.inputs, shifted, options, truth);
  EXPECT_EQ(plain.bins, other.bins);
  EXPECT_NEAR(other.objective, plain.objective, 1e-9 * plain.objective);
  EXPECT_NEAR(other.mean_angle_error, plain.mean_angle_error, 1e-9);
  EXPECT_LT(other.mean_angle_error, 2.0 * std::numbers::pi / 180.0);
}

TEST(Identify, ParameterNamesMapOntoTheScene) {
  Scene scene = scene_source().make();
  const FitParameter all = parse_fit_parameter("magnets[*].remanence", scene, "--fit");
  set_parameter_value(scene, all, 1.2);
  for (const MagnetSpec& m : scene.instrument.magnets) EXPECT_EQ(m.remanence, 1.2);
  const FitParameter distal = parse_fit_parameter("instrument.segments[1].young_modulus", scene, "--fit");
  EXPECT_EQ(parameter_value(scene, distal), 40e6);
  EXPECT_TRUE(distal.logarithmic());
  const FitParameter damping = parse_fit_parameter("damping.rayleigh_stiffness", scene, "--fit");
  EXPECT_FALSE(damping.logarithmic());
  EXPECT_EQ(parameter_value(scene, damping), 0.01);
  // Every parameter is named by the scene key path that `sweep --set` uses; the short forms mean the same.
  EXPECT_EQ(all.path, "instrument.magnets[*].remanence");
  EXPECT_EQ(distal.path, "instrument.segments[1].young_modulus");
  EXPECT_EQ(parse_fit_parameter("segments[1].young_modulus", scene, "--fit").path, distal.path);
  EXPECT_EQ(damping.path, "instrument.damping.rayleigh_stiffness");
  EXPECT_EQ(parse_fit_parameter("instrument.damping.rayleigh_stiffness", scene, "--fit").kind, damping.kind);
  EXPECT_EQ(parse_fit_parameter("contact.friction", scene, "--fit").path, "contact.friction");
  EXPECT_EQ(parse_fit_parameter("instrument.magnets[2].remanence", scene, "--fit").index, 2);
}

void expect_input_error(const std::function<void()>& body, const std::string& key, const std::string& expected) {
  try {
    body();
    ADD_FAILURE() << "no InputError for " << key;
  } catch (const InputError& error) {
    EXPECT_THAT(error.key(), HasSubstr(key));
    EXPECT_THAT(error.expected(), HasSubstr(expected));
  }
}

TEST(Identify, BadOptionsAreInputErrors) {
  const SceneSource scene = scene_source();
  const Scene& s = scene.prototype();
  expect_input_error([&] { parse_fit_parameter("segments[0].youngs_modulus", s, "--fit"); },
                     "segments[0].youngs_modulus", "segments[i].young_modulus");
  expect_input_error([&] { parse_fit_parameter("stiffness", s, "--fit"); }, "stiffness", "a parameter name");
  expect_input_error([&] { parse_fit_parameter("segments[2].young_modulus", s, "--fit"); }, "segments[2].young_modulus",
                     "an index below 2");
  expect_input_error([&] { parse_fit_parameter("magnets[99999999999].remanence", s, "--fit"); },
                     "magnets[99999999999].remanence", "an index below 3");
  expect_input_error([&] { parse_fit_parameters("magnets[*].remanence,magnets[1].remanence", s, "--fit"); },
                     "magnets[1].remanence", "once");
  expect_input_error([&] { parse_fit_parameters("segments[0].young_modulus,", s, "--fit"); }, "", "comma-separated");

  const Experiment& e = experiment();
  IdentifyOptions options = moduli_fit(s, 0.5 * kProximalModulus, 1.5 * kDistalModulus);
  options.parameters[1].start = 2e10;  // above its upper bound
  expect_input_error([&] { identify(scene, e.inputs, e.tracked, options); }, "--start", "within its bounds");
  options = moduli_fit(s, 0.5 * kProximalModulus, 1.5 * kDistalModulus);
  options.parameters[0].lower = 0.0;  // a modulus is fitted as its logarithm
  expect_input_error([&] { identify(scene, e.inputs, e.tracked, options); }, "--bounds", "positive lower bound");
  options = moduli_fit(s, 0.5 * kProximalModulus, 1.5 * kDistalModulus);
  options.parameters.clear();
  expect_input_error([&] { identify(scene, e.inputs, e.tracked, options); }, "--fit", "at least one");
  options = moduli_fit(s, 0.5 * kProximalModulus, 1.5 * kDistalModulus);
  options.compare.window = Eigen::Vector2d(2.0, 1.0);
  expect_input_error([&] { identify(scene, e.inputs, e.tracked, options); }, "--window", "positive length");
}

}  // namespace
}  // namespace mcrsim::analysis
