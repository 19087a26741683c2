// Fitting an MPEM calibration to noisy measurements of a system whose true field is known (coils from geometry).
#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "mcrsim/field/calibration_fit.hpp"
#include "field_test_util.hpp"
#include "mcrsim/field/coils.hpp"

namespace mcrsim {
namespace {

std::vector<CalibrationMeasurement> measure(const CoilSystem& system, int count, double noise, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> position(-0.05, 0.05);
  std::uniform_real_distribution<double> current(-30.0, 30.0);
  std::normal_distribution<double> error(0.0, noise);
  std::vector<CalibrationMeasurement> data;
  for (int i = 0; i < count; ++i) {
    CalibrationMeasurement m;
    m.position = {position(rng), position(rng), position(rng)};
    m.currents = Eigen::Vector3d(current(rng), current(rng), current(rng));
    m.field = field_for_currents(system, m.position, m.currents).b;
    if (noise > 0) m.field += Eigen::Vector3d(error(rng), error(rng), error(rng));
    data.push_back(m);
  }
  return data;
}

TEST(CalibrationFit, FitsACoilSystemFromNoisyMeasurementsAndPredictsHeldOutPoints) {
  // 200 noisy measurements, 100 held-out points.
  const CoilSystem system = default_three_coil_system();
  // 0.05 mT noise on fields of ~10-40 mT.
  const auto training = measure(system, 200, 5e-5, 1);
  const auto held_out = measure(system, 100, 0.0, 2);
  CalibrationFitOptions options;
  options.exterior_order = 3;
  const CalibrationFitResult fit = fit_calibration(training, options);
  ASSERT_EQ(fit.calibration.coil_count(), 3);
  double worst = 0;
  for (const auto& m : held_out) {
    const Eigen::Vector3d predicted = field_for_currents(fit.calibration, m.position, m.currents).b;
    worst = std::max(worst, (predicted - m.field).norm() / m.field.norm());
  }
  EXPECT_LT(worst, 0.01);
  std::printf("calibration fit: training rms %.3g T (%.3g relative), held-out worst %.3g of |b|, %d iterations\n",
              fit.rms_error, fit.relative_rms_error, worst, fit.iterations);

  // The written calibration reads back to the same model.
  const MpemCalibration back = MpemCalibration::read(YamlReader::from_string(fit.calibration.to_yaml(), "fit.yaml"));
  for (const auto& m : held_out) {
    const Eigen::Vector3d a = field_for_currents(fit.calibration, m.position, m.currents).b;
    const Eigen::Vector3d b = field_for_currents(back, m.position, m.currents).b;
    EXPECT_LE((a - b).norm(), 1e-14 * a.norm());
  }
}

TEST(CalibrationFit, LinearFitRecoversExactCoefficientsForKnownGeometry) {
  // Data made by an MPEM model itself: with its geometry given, the linear step alone must return its coefficients.
  MpemCalibration truth;
  for (int j = 0; j < 2; ++j) {
    MpemCoil coil;
    coil.name = "Coil_" + std::to_string(j);
    MpemSource s;
    s.name = "Src_0";
    s.position = Eigen::Vector3d(0.3 * j - 0.15, 0.3, 0.05 * j);
    s.direction = Eigen::Vector3d(0.2, 1.0, -0.3 * j).normalized();
    s.exterior = {2e-5 * (j + 1), -3e-7, 4e-9};
    coil.sources.push_back(s);
    truth.coils.push_back(coil);
  }
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-0.05, 0.05);
  std::vector<CalibrationMeasurement> data;
  for (int i = 0; i < 60; ++i) {
    CalibrationMeasurement m;
    m.position = {u(rng), u(rng), u(rng)};
    m.currents = Eigen::Vector2d(100 * u(rng), 100 * u(rng));
    m.field = field_for_currents(truth, m.position, m.currents).b;
    data.push_back(m);
  }
  MpemCalibration guess = truth;
  for (auto& c : guess.coils) c.sources[0].exterior.assign(3, 0.0);
  const double error = fit_coefficients(guess, data);
  EXPECT_LT(error, 1e-15);
  for (std::size_t j = 0; j < 2; ++j) {
    for (std::size_t k = 0; k < 3; ++k) {
      const double ref = truth.coils[j].sources[0].exterior[k];
      EXPECT_NEAR(guess.coils[j].sources[0].exterior[k], ref, 1e-8 * std::abs(ref));
    }
  }
}

TEST(CalibrationFit, RefinesAPerturbedNavionGeometryBackToTheCalibration) {
  const std::string cal_path = test::navion_file("Navion_2_Calibration_24-02-2020.yaml");
  if (!test::have_file(cal_path)) GTEST_SKIP() << "shared data missing: " << cal_path;
  const MpemCalibration navion = MpemCalibration::load(cal_path);
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(-0.08, 0.08);
  auto sample = [&](int count) {
    std::vector<CalibrationMeasurement> data;
    for (int i = 0; i < count; ++i) {
      CalibrationMeasurement m;
      m.position = {u(rng), u(rng), u(rng)};
      m.currents = Eigen::Vector3d(100 * u(rng), 100 * u(rng), 100 * u(rng));
      m.field = field_for_currents(navion, m.position, m.currents).b;
      data.push_back(m);
    }
    return data;
  };
  const auto training = sample(150);
  const auto held_out = sample(50);
  // Start 3 mm and a few degrees away from the real sources; keep the three sources per coil.
  MpemCalibration start = navion;
  for (auto& coil : start.coils) {
    for (auto& s : coil.sources) {
      s.position += Eigen::Vector3d(0.003, -0.002, 0.001);
      s.direction = (s.direction + Eigen::Vector3d(0.03, 0.0, -0.02)).normalized();
    }
  }
  CalibrationFitOptions options;
  options.sources_per_coil = 3;
  options.exterior_order = 1;
  options.max_iterations = 25;
  auto held_out_error = [&](const MpemCalibration& cal) {
    double worst = 0;
    for (const auto& m : held_out) {
      const Eigen::Vector3d predicted = field_for_currents(cal, m.position, m.currents).b;
      worst = std::max(worst, (predicted - m.field).norm() / m.field.norm());
    }
    return worst;
  };
  options.refine_geometry = false;
  const double linear_only = held_out_error(fit_calibration(training, options, &start).calibration);
  options.refine_geometry = true;
  const CalibrationFitResult fit = fit_calibration(training, options, &start);
  const double refined = held_out_error(fit.calibration);
  // Coil 0's two nearly opposite dipoles make this a badly conditioned problem; the refinement must still move
  // the geometry most of the way back.
  EXPECT_LT(refined, 0.1 * linear_only);
  std::printf(
      "Navion geometry refit from a perturbed start: held-out worst %.3g of |b| (linear fit alone %.3g), %d "
      "iterations\n",
      refined, linear_only, fit.iterations);
}

}  // namespace
}  // namespace mcrsim
