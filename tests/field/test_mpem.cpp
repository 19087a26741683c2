// MPEM calibration model: the Navion golden vectors of the reference library, the reader's checks, and the
// physics of arbitrary-order expansions against an independently evaluated potential.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

#include "field_test_util.hpp"
#include "mcrsim/core/error.hpp"
#include "mcrsim/core/numeric_csv.hpp"
#include "mcrsim/field/currents.hpp"
#include "mcrsim/field/mpem.hpp"

namespace mcrsim {
namespace {

using test::have_file;
using test::navion_file;

// Two coils: one with interior terms up to order 3 plus an exterior source of order 2, one exterior of order 3.
const char* kSyntheticCalibration = R"(
System_Name: Synthetic
Coil_List: [Coil_0, Coil_1]
Coil_0:
  Source_List: [Src_0, Src_1]
  Src_0:
    A_Coeff: [0.004, -0.03, 0.2]
    B_Coeff: ~
    Source_Direction: [0.2, -0.5, 0.84]
    Source_Position: [0.01, 0.3, -0.05]
  Src_1:
    A_Coeff: ~
    B_Coeff: [-0.0004, 0.00003]
    Source_Direction: [1.0, 0.0, 0.0]
    Source_Position: [-0.25, 0.05, 0.02]
Coil_1:
  Source_List: [Src_0]
  Src_0:
    A_Coeff: ~
    B_Coeff: [0.0003, -0.00005, 0.00001]
    Source_Direction: [-0.3, 0.7, 0.64]
    Source_Position: [0.1, -0.3, 0.2]
Workspace_Dimensions: [[-0.1, 0.1], [-0.1, 0.1], [-0.1, 0.1]]
)";

MpemCalibration synthetic() {
  return MpemCalibration::read(YamlReader::from_string(kSyntheticCalibration, "synthetic.yaml"));
}

// The potential written straight from the README formula with the standard library's Legendre polynomials.
double independent_potential(const MpemSource& s, const Eigen::Vector3d& p) {
  const Eigen::Vector3d r = p - s.position;
  const double rho = r.norm();
  const double u = r.dot(s.direction) / rho;
  double phi = 0;
  for (std::size_t k = 0; k < s.interior.size(); ++k) {
    const auto n = static_cast<unsigned>(k + 1);
    phi += s.interior[k] * std::pow(rho, n) * std::legendre(n, u);
  }
  for (std::size_t k = 0; k < s.exterior.size(); ++k) {
    const auto n = static_cast<unsigned>(k + 1);
    phi += s.exterior[k] * std::pow(rho, -static_cast<double>(n + 1)) * std::legendre(n, u);
  }
  return phi;
}

double coil_potential(const MpemCoil& coil, const Eigen::Vector3d& p) {
  double phi = 0;
  for (const auto& s : coil.sources) phi += independent_potential(s, p);
  return phi;
}

// Fourth-order central differences: truncation (h/L)^4, so h = 1e-4 m leaves ~1e-12 relative.
Eigen::Vector3d gradient4(const std::function<double(const Eigen::Vector3d&)>& f, const Eigen::Vector3d& p, double h) {
  Eigen::Vector3d g;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d e = h * Eigen::Vector3d::Unit(k);
    g[k] = (-f(p + 2 * e) + 8 * f(p + e) - 8 * f(p - e) + f(p - 2 * e)) / (12 * h);
  }
  return g;
}

std::vector<Eigen::Vector3d> random_points(int count, double half_width, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> d(-half_width, half_width);
  std::vector<Eigen::Vector3d> out;
  for (int i = 0; i < count; ++i) out.emplace_back(d(rng), d(rng), d(rng));
  return out;
}

std::string cell_name(char matrix, int row, int col) {
  std::string name(1, matrix);
  name += static_cast<char>('0' + row);
  name += static_cast<char>('0' + col);
  return name;
}

TEST(Mpem, MatchesNavionGoldenVectorsOfTheReferenceLibrary) {
  const std::string cal_path = navion_file("Navion_2_Calibration_24-02-2020.yaml");
  const std::string golden_path = navion_file("mpem_golden_public.csv");
  if (!have_file(cal_path) || !have_file(golden_path)) {
    GTEST_SKIP() << "shared data missing: " << cal_path << " or " << golden_path
                 << " (needs ../shared next to the repo)";
  }
  const MpemCalibration dipoles = MpemCalibration::load(cal_path);
  ASSERT_EQ(dipoles.coil_count(), 3);
  // A zero second-order term sends every source through the general-order expansion instead of the dipole form.
  MpemCalibration general = dipoles;
  for (auto& coil : general.coils)
    for (auto& s : coil.sources) s.exterior.push_back(0.0);
  const NumericCsv golden = read_numeric_csv(golden_path, {.allow_empty_cells = true});
  const auto col = [&](const std::string& name) { return golden.require(name, "a column of the golden file"); };
  for (const MpemCalibration* model : {&dipoles, static_cast<const MpemCalibration*>(&general)}) {
    const MpemCalibration& cal = *model;
    ASSERT_EQ(golden.rows(), 150);
    double worst_A = 0, worst_G = 0, worst_BI = 0, worst_IB = 0;
    int ops_rows = 0;
    FieldActuation A;
    GradientActuation G;
    for (Eigen::Index r = 0; r < golden.rows(); ++r) {
      const auto row = golden.values.row(r);
      const Eigen::Vector3d p(row(col("x")), row(col("y")), row(col("z")));
      actuation(cal, p, A, G);
      Eigen::Matrix3d A_ref;
      Eigen::Matrix<double, 5, 3> G_ref;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) A_ref(i, j) = row(col(cell_name('A', i, j)));
      for (int k = 0; k < 5; ++k)
        for (int j = 0; j < 3; ++j) G_ref(k, j) = row(col(cell_name('G', k, j)));
      const double scale_A = A_ref.cwiseAbs().maxCoeff();
      const double scale_G = G_ref.cwiseAbs().maxCoeff();
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j)
          EXPECT_LE(std::abs(A(i, j) - A_ref(i, j)), 1e-12 * scale_A + 1e-15) << "point " << r;
      for (int k = 0; k < 5; ++k)
        for (int j = 0; j < 3; ++j)
          EXPECT_LE(std::abs(G(k, j) - G_ref(k, j)), 1e-12 * scale_G + 1e-15) << "point " << r;
      worst_A = std::max(worst_A, (A - A_ref).cwiseAbs().maxCoeff() / scale_A);
      worst_G = std::max(worst_G, (G - G_ref).cwiseAbs().maxCoeff() / scale_G);
      EXPECT_EQ(cal.in_workspace(p), row(col("in_workspace")) == 1.0) << "point " << r;

      if (row(col("has_ops")) == 1.0) {
        ++ops_rows;
        const Eigen::Vector3d BI_ref(golden.at(r, col("Bx_I")), golden.at(r, col("By_I")), golden.at(r, col("Bz_I")));
        const Eigen::Vector3d IB_ref(golden.at(r, col("I0_B")), golden.at(r, col("I1_B")), golden.at(r, col("I2_B")));
        const Eigen::Vector3d BI = field_for_currents(cal, p, Eigen::Vector3d(1, -2, 3)).b;
        const Eigen::VectorXd IB = currents_for_field(A, Eigen::Vector3d(0.01, 0.02, -0.005)).currents;
        EXPECT_LE((BI - BI_ref).norm(), 1e-10 * BI_ref.norm()) << "point " << r;
        EXPECT_LE((IB - IB_ref).norm(), 1e-10 * IB_ref.norm()) << "point " << r;
        worst_BI = std::max(worst_BI, (BI - BI_ref).norm() / BI_ref.norm());
        worst_IB = std::max(worst_IB, (IB - IB_ref).norm() / IB_ref.norm());
      }
    }
    EXPECT_EQ(ops_rows, 10);
    std::printf("Navion golden (%s): max |dA|/max|A| %.2e, max |dG|/max|G| %.2e, B_I rel %.2e, I_B rel %.2e\n",
                model == &dipoles ? "dipole form" : "general expansion", worst_A, worst_G, worst_BI, worst_IB);
  }
}

TEST(Mpem, FieldIsMinusTheGradientOfAnIndependentlyEvaluatedPotential) {
  const MpemCalibration cal = synthetic();
  double worst_field = 0, worst_gradient = 0, worst_potential = 0;
  for (const auto& p : random_points(40, 0.1, 7)) {
    for (int j = 0; j < cal.coil_count(); ++j) {
      const MpemCoil& coil = cal.coils[static_cast<std::size_t>(j)];
      auto phi = [&](const Eigen::Vector3d& q) { return coil_potential(coil, q); };
      Eigen::Vector3d b;
      Eigen::Matrix3d G;
      cal.coil_field(j, p, b, G);
      const Eigen::Vector3d b_ref = -gradient4(phi, p, 1e-4);
      // The Hessian by fourth-order differences of the (independent) gradient: -d/dp_k of grad phi.
      Eigen::Matrix3d G_ref;
      for (int k = 0; k < 3; ++k) {
        const double h = 1e-3;
        const Eigen::Vector3d e = h * Eigen::Vector3d::Unit(k);
        G_ref.col(k) = -(-gradient4(phi, p + 2 * e, 1e-4) + 8 * gradient4(phi, p + e, 1e-4) -
                         8 * gradient4(phi, p - e, 1e-4) + gradient4(phi, p - 2 * e, 1e-4)) /
                       (12 * h);
      }
      worst_field = std::max(worst_field, (b - b_ref).norm() / b_ref.norm());
      worst_gradient = std::max(worst_gradient, (G - G_ref).norm() / G_ref.norm());
      double model_phi = 0;
      for (const auto& s : coil.sources) model_phi += mpem_potential(s, p);
      worst_potential = std::max(worst_potential, std::abs(model_phi - phi(p)) / std::abs(phi(p)));
    }
  }
  EXPECT_LT(worst_field, 1e-9);
  EXPECT_LT(worst_gradient, 1e-6);
  EXPECT_LT(worst_potential, 1e-12);
  std::printf("order-3 synthetic: field vs -grad phi %.2e, gradient vs -hess phi %.2e, potential %.2e\n", worst_field,
              worst_gradient, worst_potential);
}

void expect_gradient_physics(const MpemCalibration& cal, const std::vector<Eigen::Vector3d>& points, const char* what) {
  double worst_fd = 0, worst_sym = 0, worst_trace = 0;
  for (const auto& p : points) {
    for (int j = 0; j < cal.coil_count(); ++j) {
      Eigen::Vector3d b;
      Eigen::Matrix3d G;
      cal.coil_field(j, p, b, G);
      const Eigen::Matrix3d G_fd = test::jacobian_by_differences(
          [&](const Eigen::Vector3d& q) {
            Eigen::Vector3d bq;
            Eigen::Matrix3d gq;
            cal.coil_field(j, q, bq, gq);
            return bq;
          },
          p, 1e-5);
      const double scale = G.norm();
      worst_fd = std::max(worst_fd, (G - G_fd).norm() / scale);
      worst_sym = std::max(worst_sym, (G - G.transpose()).norm() / scale);
      worst_trace = std::max(worst_trace, std::abs(G.trace()) / scale);
    }
  }
  EXPECT_LT(worst_fd, 1e-7) << what;
  EXPECT_LT(worst_sym, 1e-14) << what;
  EXPECT_LT(worst_trace, 1e-12) << what;
  std::printf("%s: gradient vs central differences %.2e, asymmetry %.2e, trace %.2e\n", what, worst_fd, worst_sym,
              worst_trace);
}

TEST(Mpem, GradientIsSymmetricTracelessAndTheDerivativeOfTheField) {
  expect_gradient_physics(synthetic(), random_points(30, 0.1, 11), "synthetic order 3");
  const std::string cal_path = navion_file("Navion_2_Calibration_24-02-2020.yaml");
  if (!have_file(cal_path)) GTEST_SKIP() << "shared data missing: " << cal_path;
  expect_gradient_physics(MpemCalibration::load(cal_path), random_points(30, 0.1, 12), "Navion");
}

TEST(Mpem, DipoleGradientDerivativeMatchesDifferencesOfTheGradient) {
  const std::string cal_path = navion_file("Navion_2_Calibration_24-02-2020.yaml");
  if (!have_file(cal_path)) GTEST_SKIP() << "shared data missing: " << cal_path;
  const MpemCalibration cal = MpemCalibration::load(cal_path);
  for (const auto& p : random_points(10, 0.1, 13)) {
    std::array<Eigen::Matrix3d, 3> d;
    ASSERT_TRUE(cal.coil_gradient_derivative(1, p, d));
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d e = 1e-5 * Eigen::Vector3d::Unit(k);
      Eigen::Vector3d b;
      Eigen::Matrix3d gp, gm;
      cal.coil_field(1, p + e, b, gp);
      cal.coil_field(1, p - e, b, gm);
      const Eigen::Matrix3d ref = (gp - gm) / 2e-5;
      EXPECT_LT((d[static_cast<std::size_t>(k)] - ref).norm(), 1e-6 * ref.norm());
    }
  }
  std::array<Eigen::Matrix3d, 3> d;
  EXPECT_FALSE(synthetic().coil_gradient_derivative(0, Eigen::Vector3d::Zero(), d));
}

TEST(Mpem, YamlRoundTripIsExact) {
  MpemCalibration cal = synthetic();
  const std::string cal_path = navion_file("Navion_2_Calibration_24-02-2020.yaml");
  if (have_file(cal_path)) cal = MpemCalibration::load(cal_path);
  const MpemCalibration back = MpemCalibration::read(YamlReader::from_string(cal.to_yaml(), "round-trip.yaml"));
  ASSERT_EQ(back.coil_count(), cal.coil_count());
  EXPECT_EQ(back.system_name, cal.system_name);
  EXPECT_EQ(back.workspace.min, cal.workspace.min);
  EXPECT_EQ(back.workspace.max, cal.workspace.max);
  for (std::size_t j = 0; j < cal.coils.size(); ++j) {
    ASSERT_EQ(back.coils[j].sources.size(), cal.coils[j].sources.size());
    for (std::size_t s = 0; s < cal.coils[j].sources.size(); ++s) {
      const auto& a = cal.coils[j].sources[s];
      const auto& b = back.coils[j].sources[s];
      EXPECT_EQ(a.interior, b.interior);
      EXPECT_EQ(a.exterior, b.exterior);
      EXPECT_EQ(a.position, b.position);
      // Re-normalised on load: a unit vector divided by its computed norm moves by a few ulps.
      EXPECT_LE((a.direction - b.direction).norm(), 4.0 * std::numeric_limits<double>::epsilon());
    }
  }
}

TEST(Mpem, DirectionsAreNormalisedAndOffsetCoilsAreBackground) {
  const MpemCalibration cal = MpemCalibration::read(YamlReader::from_string(R"(
System_Name: WithOffset
Coil_List: [Coil_0, Field_Offset]
Coil_0:
  Source_List: [Src_0]
  Src_0: {A_Coeff: ~, B_Coeff: 0.0003, Source_Direction: [0, 0, 2], Source_Position: [0, 0, -0.3]}
Field_Offset:
  Source_List: [Src_0]
  Src_0: {A_Coeff: [-0.001], B_Coeff: ~, Source_Direction: [0, 1, 0], Source_Position: [0, 0, 0]}
Workspace_Dimensions: [[-0.1, 0.1], [-0.1, 0.1], [-0.1, 0.1]]
)",
                                                                            "offset.yaml"));
  ASSERT_EQ(cal.coil_count(), 1);
  EXPECT_EQ(cal.coils[0].sources[0].direction, Eigen::Vector3d(0, 0, 1));
  ASSERT_EQ(cal.coils[0].sources[0].exterior.size(), 1u);  // a bare scalar is a one-element list
  // a_1 = -0.001 along y: b = -grad(a_1 rho P_1) = -a_1 y^ = +1 mT along y, with no gradient.
  const Eigen::Vector3d p(0.02, -0.01, 0.03);
  const FieldSample off = field_for_currents(cal, p, Eigen::VectorXd::Zero(1));
  EXPECT_NEAR((off.b - Eigen::Vector3d(0, 0.001, 0)).norm(), 0.0, 1e-18);
  EXPECT_NEAR(off.gradient.norm(), 0.0, 1e-15);
  // Dipole on the axis: b = b_1 (3u r^ - z)/rho^3 = 2 b_1 / rho^3 along z.
  FieldActuation A;
  field_actuation(cal, Eigen::Vector3d(0, 0, 0), A);
  EXPECT_NEAR(A(2, 0), 2 * 0.0003 / (0.3 * 0.3 * 0.3), 1e-15);
  const FieldSample on = field_for_currents(cal, Eigen::Vector3d::Zero(), Eigen::VectorXd::Ones(1));
  EXPECT_NEAR(on.b.y(), 0.001, 1e-15);  // background added to the field of currents
}

void expect_input_error(const std::string& yaml, const std::string& key_fragment, const std::string& what_fragment) {
  try {
    MpemCalibration::read(YamlReader::from_string(yaml, "bad.yaml"));
    ADD_FAILURE() << "no error for a calibration that should fail at " << key_fragment;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "bad.yaml");
    EXPECT_NE(e.key().find(key_fragment), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(what_fragment), std::string::npos) << e.what();
  }
}

std::string with_source(const std::string& source_body) {
  return "System_Name: S\nCoil_List: [Coil_0]\nCoil_0:\n  Source_List: [Src_0]\n  Src_0: " + source_body +
         "\nWorkspace_Dimensions: [[-0.1, 0.1], [-0.1, 0.1], [-0.1, 0.1]]\n";
}

TEST(Mpem, MalformedCalibrationsNameFileAndKey) {
  expect_input_error(with_source("{A_Coeff: [1], B_Coeff: [1], Source_Direction: [0,0,1], Source_Position: [0,0,0]}"),
                     "Coil_0.Src_0", "exactly one of A_Coeff / B_Coeff");
  expect_input_error(with_source("{A_Coeff: ~, B_Coeff: ~, Source_Direction: [0,0,1], Source_Position: [0,0,0]}"),
                     "Coil_0.Src_0", "neither");
  expect_input_error(with_source("{A_Coeff: ~, B_Coeff: [1], Source_Direction: [0,0], Source_Position: [0,0,0]}"),
                     "Coil_0.Src_0.Source_Direction", "3 numbers");
  expect_input_error(with_source("{A_Coeff: ~, B_Coeff: [1], Source_Direction: [0,0,0], Source_Position: [0,0,0]}"),
                     "Coil_0.Src_0.Source_Direction", "non-zero");
  expect_input_error(with_source("{A_Coeff: ~, B_Coeff: [1, x], Source_Direction: [0,0,1], Source_Position: [0,0,0]}"),
                     "Coil_0.Src_0.B_Coeff", "number");
  expect_input_error(with_source("{A_Coeff: ~, B_Coeff: [1], Source_Direction: [0,0,1], Source_Position: [0,0,0], "
                                 "Source_Positon: 1}"),
                     "Coil_0.Src_0.Source_Positon", "unknown key");
  expect_input_error(with_source("{A_Coeff: ~, B_Coeff: [1], Source_Direction: [0,0,1]}"),
                     "Coil_0.Src_0.Source_Position", "missing");
  expect_input_error(
      "System_Name: S\nCoil_List: [Coil_0, Coil_1]\nCoil_0:\n  Source_List: [Src_0]\n  Src_0: "
      "{A_Coeff: ~, B_Coeff: [1], Source_Direction: [0,0,1], Source_Position: [0,0,0]}\n"
      "Workspace_Dimensions: [[-0.1, 0.1], [-0.1, 0.1], [-0.1, 0.1]]\n",
      "Coil_1", "missing");
  expect_input_error(with_source("{A_Coeff: ~, B_Coeff: [1], Source_Direction: [0,0,1], Source_Position: [0,0,0]}") +
                         "Sytem_Name: x\n",
                     "Sytem_Name", "did you mean");
  expect_input_error(
      "System_Name: S\nCoil_List: [Coil_0]\nCoil_0:\n  Source_List: [Src_0]\n  Src_0: "
      "{A_Coeff: ~, B_Coeff: [1], Source_Direction: [0,0,1], Source_Position: [0,0,0]}\n"
      "Workspace_Dimensions: [[-0.1, 0.1], [0.1, -0.1], [-0.1, 0.1]]\n",
      "Workspace_Dimensions[1]", "min <= max");
}

}  // namespace
}  // namespace mcrsim
